# SPDX-License-Identifier: Apache-2.0
# Shared test helpers. The counting allocator replaces the global operator
# new/delete of the binary that links it: give such a test its own binary and
# add it with followd_counting_allocator_test() (tests/CMakeLists.txt).
add_library(followd_counting_allocator OBJECT counting_allocator.cpp)
target_include_directories(followd_counting_allocator PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(followd_counting_allocator PRIVATE followd::warnings)
# See followd_counting_allocator_test: GCC 12's false positive under ASan.
target_compile_options(followd_counting_allocator PRIVATE -Wno-mismatched-new-delete)
