# SPDX-License-Identifier: Apache-2.0
# Pure logic joining tracker, re-detector and servo: no threads, no hardware.
followd_library(guider
  SOURCES params.cpp
  PUBLIC_LIBS followd::redetect followd::servo)
