// SPDX-License-Identifier: Apache-2.0
// followd: the person-following guider. One binary, subcommands per use.
#include <cstdio>
#include <iostream>

#include <spdlog/spdlog.h>

#include "app/commands.hpp"

int main(int argc, char** argv) {
  using namespace followd::app;
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ [%n] %v");
  CLI::App app{"followd: a real-time guider that makes a differential-drive robot follow a person"};
  app.require_subcommand(0, 1);
  app.failure_message(CLI::FailureMessage::help);  // a bad argument prints what was wrong and the usage
  GlobalOptions g;
  bool print = false;
  std::string check_path;
  app.add_option("-c,--config", g.config_path, "configuration file (TOML)")->check(CLI::ExistingFile);
  app.add_option("--log-level", g.log_level, "override daemon.log_level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_flag("--print-config", print, "print the effective configuration and exit");
  app.add_option("--check-config", check_path, "validate FILE and exit (0 = valid)");

  CommandRunner run;
  add_run_command(app, g, run);
  add_replay_command(app, g, run);
  add_sim_command(app, g, run);
  add_bench_command(app, g, run);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (!check_path.empty()) {
      (void)load_config(check_path);
      std::cout << check_path << ": ok\n";
      return 0;
    }
    if (print) {
      std::cout << print_config(load_effective_config(g));
      return 0;
    }
    if (!run) {
      std::cerr << "followd: no subcommand given\n" << app.help();
      return 2;
    }
    return run();
  } catch (const ConfigError& e) {
    for (const auto& p : e.problems()) std::cerr << "config error: " << p << '\n';
    return 1;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
