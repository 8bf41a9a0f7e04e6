# SPDX-License-Identifier: Apache-2.0
# Developer tools (followd-eval, simulator, benchmarks): one folder each.
followd_add_subdirs()
