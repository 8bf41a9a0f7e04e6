# SPDX-License-Identifier: Apache-2.0
followd_library(track
  SOURCES params.cpp colour_histogram.cpp features.cpp scale_filter.cpp correlation.cpp kcf_tracker.cpp sample.cpp factory.cpp opencv_peers.cpp tcb.cpp
  PUBLIC_LIBS followd::core opencv_core opencv_imgproc
  PRIVATE_LIBS opencv_video opencv_tracking)
