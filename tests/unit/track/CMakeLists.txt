# SPDX-License-Identifier: Apache-2.0
followd_test(test_track unit SOURCES test_kcf_tracker.cpp test_tcb.cpp test_scale_filter.cpp test_motion_prediction.cpp
  test_ego_shift.cpp
  LIBS followd::track followd::eval)
