# SPDX-License-Identifier: Apache-2.0
# Whole-binary checks of the followd command line.
add_test(NAME cli_check_config COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_config_cli.sh
         $<TARGET_FILE:followd> ${PROJECT_SOURCE_DIR}/config)
set_tests_properties(cli_check_config PROPERTIES LABELS system TIMEOUT 60)

followd_add_subdirs()
