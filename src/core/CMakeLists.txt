# SPDX-License-Identifier: Apache-2.0
# Foundation types: no OpenCV, no hardware. Everything else depends on this.
followd_library(core
  SOURCES time.cpp camera_model.cpp rt_thread.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/src
  PUBLIC_LIBS Threads::Threads)
