# SPDX-License-Identifier: Apache-2.0
# Lock-free hand-off, schedules, histograms (run them under TSan: tsan preset).
followd_test(test_pipeline_core unit
  SOURCES test_spsc_ring.cpp test_mailbox.cpp test_periodic.cpp
  LIBS followd::core)
