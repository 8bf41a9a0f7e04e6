# SPDX-License-Identifier: Apache-2.0
# `followd bench --simulate` end to end: the CiA 402 simulator on the
# in-memory bus, and the Modbus slave simulator on a real pty; the JSON
# report is checked scenario by scenario.
followd_test(test_bench integration SERIAL SOURCES test_bench.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 120)
target_compile_definitions(test_bench PRIVATE FOLLOWD_BIN="$<TARGET_FILE:followd>")
add_dependencies(test_bench followd)
