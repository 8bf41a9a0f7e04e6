// SPDX-License-Identifier: Apache-2.0
// Shared by every subcommand; kept out of main.cpp so tests and tools that
// link followd::app (and so the subcommands) link without main().
#include <spdlog/spdlog.h>

#include "app/commands.hpp"

namespace followd::app {

Config load_effective_config(const GlobalOptions& g) {
  Config c = g.config_path.empty() ? Config{} : load_config(g.config_path);
  const std::string level = g.log_level.empty() ? c.daemon.log_level : g.log_level;
  spdlog::set_level(spdlog::level::from_str(level));
  return c;
}

}  // namespace followd::app
