# SPDX-License-Identifier: Apache-2.0
followd_test(test_redetect unit
  SOURCES test_loss_detector.cpp test_target_memory.cpp test_redetector.cpp test_hog_detector.cpp
  LIBS followd::redetect opencv_videoio)
