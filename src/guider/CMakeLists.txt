# SPDX-License-Identifier: Apache-2.0
# Pure logic joining tracker, re-detector and servo: no threads, no hardware.
followd_library(guider
  SOURCES params.cpp vision_worker.cpp servo_stage.cpp
  PUBLIC_LIBS followd::redetect followd::servo followd::hal)
