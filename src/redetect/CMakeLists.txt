# SPDX-License-Identifier: Apache-2.0
followd_library(redetect
  SOURCES params.cpp
  PUBLIC_LIBS followd::track opencv_objdetect)
