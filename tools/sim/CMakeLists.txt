# SPDX-License-Identifier: Apache-2.0
# followd::simworld: the closed-loop simulator's world, renderer, people,
# plant, HAL device adapters, metrics and plots (used by `followd sim` and
# tests/integration/sim).
followd_library(simworld
  SOURCES scenario.cpp world.cpp textures.cpp renderer.cpp plant.cpp devices.cpp metrics.cpp runner.cpp
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_LIBS followd::app followd::core followd::hal followd::hal_sim followd::servo opencv_core opencv_imgproc
              nlohmann_json::nlohmann_json
  PRIVATE_LIBS fmt::fmt opencv_imgcodecs opencv_videoio opencv_calib3d)
target_include_directories(followd_simworld PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
