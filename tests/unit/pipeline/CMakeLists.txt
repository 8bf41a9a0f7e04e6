# SPDX-License-Identifier: Apache-2.0
# Lock-free hand-off, schedules, histograms, the pipeline on fakes (run them
# under TSan: tsan preset), and the allocation-free servo loop.
followd_test(test_pipeline_core unit
  SOURCES test_spsc_ring.cpp test_mailbox.cpp test_periodic.cpp
  LIBS followd::core)
followd_test(test_pipeline_threads unit SOURCES test_pipeline_threads.cpp LIBS followd::app)
# Own binary: it replaces the global operator new.
followd_test(test_servo_no_alloc unit SOURCES test_servo_no_alloc.cpp LIBS followd::app)
followd_counting_allocator_test(test_servo_no_alloc)
followd_test(test_config_keys unit SOURCES test_config_keys.cpp LIBS followd::app)
followd_test(test_range_rounds unit SOURCES test_range_rounds.cpp LIBS followd::app followd::hal_linux followd::hal_sim)
