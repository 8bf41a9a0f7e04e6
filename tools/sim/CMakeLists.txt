# SPDX-License-Identifier: Apache-2.0
# followd::simworld: the closed-loop simulator's world, renderer, people,
# plant, HAL device adapters, metrics and plots (used by `followd sim` and
# tests/integration/sim).
followd_library(simworld
  SOURCES scenario.cpp world.cpp textures.cpp renderer.cpp figure.cpp plant.cpp devices.cpp metrics.cpp runner.cpp people_check.cpp
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC_LIBS followd::app followd::core followd::hal followd::hal_sim followd::servo opencv_core opencv_imgproc
              nlohmann_json::nlohmann_json
  PRIVATE_LIBS fmt::fmt opencv_imgcodecs opencv_videoio opencv_calib3d)
target_include_directories(followd_simworld PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# followd-sim-detect: hit rates of the people detector on the rendered people.
followd_executable(followd-sim-detect SOURCES detect_main.cpp
  LIBS followd::simworld CLI11::CLI11 fmt::fmt opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_compile_definitions(followd-sim-detect PRIVATE FOLLOWD_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")
