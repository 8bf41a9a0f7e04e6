# SPDX-License-Identifier: Apache-2.0
followd_library(hal_linux
  SOURCES placeholder.cpp
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_LIBS followd::hal
  PRIVATE_LIBS PkgConfig::GPIOD PkgConfig::MODBUS ${JPEG_LIBRARIES})
