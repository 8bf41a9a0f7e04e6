# SPDX-License-Identifier: Apache-2.0
followd_library(track
  SOURCES params.cpp
  PUBLIC_LIBS followd::core opencv_core opencv_imgproc)
