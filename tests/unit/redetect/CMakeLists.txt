# SPDX-License-Identifier: Apache-2.0
followd_test(test_redetect unit
  SOURCES test_loss_detector.cpp test_target_memory.cpp test_redetector.cpp test_hog_detector.cpp
          test_long_term_camera.cpp test_redetector_real.cpp
  LIBS followd::redetect followd::eval followd::hal_sim opencv_videoio)
