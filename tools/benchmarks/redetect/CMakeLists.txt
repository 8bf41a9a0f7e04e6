# SPDX-License-Identifier: Apache-2.0
followd_executable(bench_redetect SOURCES bench_tracked_frame.cpp
  LIBS followd::redetect followd::track benchmark::benchmark benchmark::benchmark_main)
