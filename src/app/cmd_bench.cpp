// SPDX-License-Identifier: Apache-2.0
// followd bench: drives on the bench (or simulated), a motion profile and
// fault injection, each reported pass/fail; exit 0 only when all passed.
#include <fstream>
#include <iostream>

#include <spdlog/spdlog.h>

#include "app/bench/bench_runner.hpp"
#include "app/bench/bench_target.hpp"
#include "app/commands.hpp"

namespace followd::app {

void add_bench_command(CLI::App& app, const GlobalOptions& g, CommandRunner& run) {
  struct Options {
    std::string drive = "canopen";
    bench::TargetOptions target;
    std::string json_path;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("bench", "motor bench test: bring-up, motion profile, fault injection");
  cmd->add_option("--drive", o->drive, "drive backend")->check(CLI::IsMember({"canopen", "modbus"}));
  cmd->add_option("--can", o->target.can_interface, "SocketCAN interface (default: drive.canopen.interface)");
  cmd->add_option("--serial", o->target.serial_path,
                  "serial device of the Modbus driver (with --simulate: path of a symlink to the pty)");
  cmd->add_flag(
      "--simulate", o->target.simulate,
      "start simulated drives (CAN: on --can when it exists, else the in-memory bus; Modbus: pty pair)");
  cmd->add_option("--fault-command", o->target.fault_command,
                  "real CAN drives: shell command that makes the left drive fault, for the drive_fault "
                  "scenario (followd-drive-sim: 'kill -USR1 PID'); without it that scenario is skipped");
  cmd->add_option("--json", o->json_path, "write the report as JSON to this file");
  cmd->callback([&run, &g, o] {
    run = [&g, o]() -> int {
      const Config c = load_effective_config(g);
      std::unique_ptr<bench::BenchTarget> target;
      try {
        if (o->drive == "canopen") {
          hal::CanopenParams p = c.drive.canopen;
          if (o->target.can_interface.empty()) o->target.can_interface = p.interface;
          p.interface = o->target.can_interface;
          target = bench::make_canopen_target(p, o->target);
        } else {
          target = bench::make_modbus_target(c.drive.modbus, o->target);
        }
      } catch (const std::exception& e) {
        std::cerr << "followd bench: " << e.what() << '\n';
        return 1;
      }
      spdlog::info("bench: {}", target->backend());
      // Command at the servo loop's configured rate, as the daemon does.
      const core::Duration command_period = core::from_seconds(1.0 / servo_params(c).rate_hz);
      const nlohmann::json report = bench::run_bench(*target, command_period);
      target.reset();  // motors stopped, simulators shut down
      if (!o->json_path.empty()) {
        std::ofstream out(o->json_path);
        out << report.dump(2) << '\n';
        if (!out) {
          std::cerr << "followd bench: cannot write " << o->json_path << '\n';
          return 1;
        }
      }
      const bool pass = report.value("pass", false);
      std::cout << "bench: " << (pass ? "PASS" : "FAIL") << '\n';
      return pass ? 0 : 1;
    };
  });
}

}  // namespace followd::app
