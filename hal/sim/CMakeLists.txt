# SPDX-License-Identifier: Apache-2.0
followd_library(hal_sim
  SOURCES placeholder.cpp
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_LIBS followd::hal)
