# SPDX-License-Identifier: Apache-2.0
followd_test(test_guider unit
  SOURCES test_vision_worker.cpp test_servo_stage.cpp
  LIBS followd::guider)
