# SPDX-License-Identifier: Apache-2.0
# The whole guider (vision worker + re-detection + servo stage + control law)
# in closed loop with a simulated drive whose rotation pans the camera.
followd_test(test_guider_reacquire integration
  SOURCES test_guider_reacquire.cpp test_guider_real_frames.cpp
  LIBS followd::app followd::eval opencv_imgproc)
# The synthetic scenes, the NCC stand-in tracker and the oracle detector of
# the re-detector's own tests.
target_include_directories(test_guider_reacquire PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/redetect)
