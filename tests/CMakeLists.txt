# SPDX-License-Identifier: Apache-2.0
# Labels: unit, integration, system, kernel, data (needs ../shared/data).
include(GoogleTest)
set(FOLLOWD_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "OTB-layout sequences; tests that need them skip when absent")

# followd_test(NAME LABEL [SERIAL] SOURCES... LIBS ...) : a gtest binary in
# <build>/bin, registered with ctest under LABEL. SERIAL: its tests run alone
# under `ctest -j` (RUN_SERIAL), for tests against a live peer on a pty or a
# socket whose time-outs a CPU-starved peer would trip (no timing is asserted;
# the peer must simply get to answer).
function(followd_test name label)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE followd::warnings GTest::gtest GTest::gtest_main GTest::gmock ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    FOLLOWD_DATA_DIR="${FOLLOWD_DATA_DIR}" FOLLOWD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # ARG_SERIAL is TRUE or FALSE (cmake_parse_arguments sets an option either way).
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT ${ARG_TIMEOUT} RUN_SERIAL ${ARG_SERIAL}
                       DISCOVERY_TIMEOUT 60)
endfunction()

# A test that counts heap allocations (tests/support/counting_allocator.hpp):
# links the replacement global operator new/delete. That counting malloc/free
# pair makes GCC 12 under ASan's -O2 -g inline both sides and report the
# (consistent) pair as mismatched, a known false positive: silenced here only.
function(followd_counting_allocator_test target)
  target_link_libraries(${target} PRIVATE followd_counting_allocator)
  target_compile_options(${target} PRIVATE -Wno-mismatched-new-delete)
endfunction()

followd_add_subdirs()
