# SPDX-License-Identifier: Apache-2.0
# Google Benchmark micro-benchmarks, one folder per module.
if(FOLLOWD_BUILD_BENCHMARKS)
  followd_add_subdirs()
endif()
