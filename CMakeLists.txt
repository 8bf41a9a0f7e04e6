# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.25)
project(followd VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time person-following guider for differential-drive robots")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every executable lands in <build>/bin, libraries in <build>/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(FOLLOWD_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(FOLLOWD_BUILD_TESTS "Build the unit, integration and system tests" ON)
option(FOLLOWD_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
set(FOLLOWD_SANITIZE "" CACHE STRING "Sanitizers: '', 'address,undefined' or 'thread'")

include(GNUInstallDirs)
include(cmake/Warnings.cmake)
include(cmake/Sanitizers.cmake)
include(cmake/Dependencies.cmake)

add_subdirectory(src/core)
add_subdirectory(hal)
add_subdirectory(src/track)
add_subdirectory(src/servo)
add_subdirectory(src/redetect)
add_subdirectory(src/guider)
add_subdirectory(src/app)
add_subdirectory(tools)

include(cmake/Packaging.cmake)

if(FOLLOWD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
