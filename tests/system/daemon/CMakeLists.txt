# SPDX-License-Identifier: Apache-2.0
# The daemon as a process: service life cycle, replay, the installed package.
followd_test(test_daemon_run system SOURCES test_run_service.cpp LIBS followd::app TIMEOUT 120)
target_compile_definitions(test_daemon_run PRIVATE FOLLOWD_BINARY="$<TARGET_FILE:followd>")
add_dependencies(test_daemon_run followd)

followd_test(test_daemon_replay system SOURCES test_replay.cpp
             LIBS fmt::fmt nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc opencv_videoio TIMEOUT 300)
target_compile_definitions(test_daemon_replay PRIVATE FOLLOWD_BINARY="$<TARGET_FILE:followd>")
add_dependencies(test_daemon_replay followd)

add_test(NAME daemon_package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_package.sh
         ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(daemon_package PROPERTIES LABELS system TIMEOUT 600 RUN_SERIAL ON)
