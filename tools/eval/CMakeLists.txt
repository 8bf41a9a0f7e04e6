# SPDX-License-Identifier: Apache-2.0
followd_library(eval
  SOURCES sequence.cpp metrics.cpp one_pass.cpp report.cpp one_pass_eval.cpp long_term.cpp
  PUBLIC_LIBS followd::track followd::redetect opencv_imgcodecs fmt::fmt nlohmann_json::nlohmann_json)
target_include_directories(followd_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
followd_executable(followd-eval SOURCES main.cpp LIBS followd::eval followd::app CLI11::CLI11)
# Micro-benchmarks of the tracker stages (features, FFT/correlation, stability map, TCB).
if(FOLLOWD_BUILD_BENCHMARKS)
  followd_executable(bench-track SOURCES bench_track.cpp LIBS followd::track benchmark::benchmark)
endif()
