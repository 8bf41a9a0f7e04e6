# SPDX-License-Identifier: Apache-2.0
# Simulated devices. Sources are globbed so each simulator is just its own files.
file(GLOB HAL_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
followd_library(hal_sim
  SOURCES ${HAL_SIM_SOURCES}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_LIBS followd::hal followd::hal_linux
  PRIVATE_LIBS PkgConfig::MODBUS opencv_imgcodecs opencv_videoio opencv_imgproc)
