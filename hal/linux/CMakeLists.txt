# SPDX-License-Identifier: Apache-2.0
# Real backends. Sources are globbed so each backend is just its own files.
file(GLOB HAL_LINUX_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
followd_library(hal_linux
  SOURCES ${HAL_LINUX_SOURCES}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_LIBS followd::hal Threads::Threads
  PRIVATE_LIBS PkgConfig::GPIOD PkgConfig::MODBUS ${JPEG_LIBRARIES} opencv_imgcodecs opencv_imgproc)
