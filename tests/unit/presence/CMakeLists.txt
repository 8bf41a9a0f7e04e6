# SPDX-License-Identifier: Apache-2.0
followd_test(test_presence unit
  SOURCES test_presence_check.cpp
  LIBS followd::redetect followd::eval)
followd_test(test_scale_anchor unit
  SOURCES test_scale_anchor.cpp
  LIBS followd::redetect followd::track)
