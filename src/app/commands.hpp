// SPDX-License-Identifier: Apache-2.0
#pragma once
// Subcommands of the `followd` binary. Each lives in its own cmd_*.cpp and
// registers itself on the CLI11 app; main() calls the add_* functions.
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "app/config.hpp"

namespace followd::app {

/// Options every subcommand sees, parsed before it runs.
struct GlobalOptions {
  std::string config_path;  ///< empty: built-in defaults
  std::string log_level;    ///< empty: from config
};

/// Loads the configuration named by the global options (or the defaults),
/// applies the log level, and returns it. Throws ConfigError.
[[nodiscard]] Config load_effective_config(const GlobalOptions& g);

/// A subcommand sets `*run` to the function main() calls after parsing,
/// returning the process exit code.
using CommandRunner = std::function<int()>;

// One line per subcommand; each issue adds its own.
void add_run_command(CLI::App& app, const GlobalOptions& g, CommandRunner& run);
void add_replay_command(CLI::App& app, const GlobalOptions& g, CommandRunner& run);
void add_sim_command(CLI::App& app, const GlobalOptions& g, CommandRunner& run);
void add_bench_command(CLI::App& app, const GlobalOptions& g, CommandRunner& run);

}  // namespace followd::app
