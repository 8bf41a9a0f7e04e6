# SPDX-License-Identifier: Apache-2.0
followd_executable(followd-detect-eval SOURCES main.cpp
  LIBS followd::redetect opencv_videoio CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
# Same cache entry as tests/CMakeLists.txt (the first definition wins).
set(FOLLOWD_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "OTB-layout sequences; tests that need them skip when absent")
target_compile_definitions(followd-detect-eval PRIVATE FOLLOWD_DATA_DIR_DEFAULT="${FOLLOWD_DATA_DIR}")
