# SPDX-License-Identifier: Apache-2.0
# followd::app: configuration, pipeline wiring, subcommands. main.cpp is the
# only place that names concrete backends.
followd_library(app
  SOURCES config.cpp config_toml.cpp daemon_params.cpp
          pipeline.cpp control.cpp hardware.cpp notify.cpp guider_parts.cpp guider_stack.cpp realtime.cpp
          commands.cpp cmd_run.cpp cmd_replay.cpp
  PUBLIC_LIBS followd::guider followd::hal followd::hal_linux followd::hal_sim
              spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE_LIBS PkgConfig::TOMLPP PkgConfig::SYSTEMD opencv_videoio opencv_imgproc)

followd_executable(followd SOURCES main.cpp
  cmd_bench.cpp bench/bench_runner.cpp bench/canopen_target.cpp bench/modbus_target.cpp
  cmd_sim.cpp
  LIBS followd::app followd::simworld)
install(TARGETS followd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_compile_definitions(followd PRIVATE
  FOLLOWD_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/tools/sim/scenarios")
