# SPDX-License-Identifier: Apache-2.0
followd_test(test_hal_replay_camera unit SOURCES test_replay_camera.cpp
  LIBS followd::hal_sim opencv_imgcodecs opencv_videoio)
followd_test(test_hal_range unit SOURCES test_ultrasonic.cpp test_sim_range_sensor.cpp
  LIBS followd::hal_sim followd::hal_linux)
followd_test(test_hal_modbus_codec unit SOURCES test_modbus_codec.cpp LIBS followd::hal)
followd_test(test_hal_v4l2 unit SOURCES test_v4l2_camera.cpp LIBS followd::hal_linux opencv_imgcodecs)
