# SPDX-License-Identifier: Apache-2.0
# followd::hal      the interfaces (hal/include) and backend-neutral pieces
# followd::hal_linux V4L2, SocketCAN + CiA 402, libmodbus, libgpiod backends
# followd::hal_sim   simulated devices: product code, used by tests, bench,
#                    replay and the simulator alike
followd_library(hal
  SOURCES common/params.cpp common/canopen_params.cpp common/modbus_params.cpp common/clock.cpp
    common/range_sensor.cpp
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_LIBS followd::core opencv_core)
add_subdirectory(linux)
add_subdirectory(sim)
