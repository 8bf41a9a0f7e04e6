// SPDX-License-Identifier: Apache-2.0
#include "app/commands.hpp"

#include <spdlog/spdlog.h>

namespace followd::app {

Config load_effective_config(const GlobalOptions& g) {
  Config c;
  if (!g.config_path.empty()) c = load_config(g.config_path);
  const std::string level = g.log_level.empty() ? c.daemon.log_level : g.log_level;
  spdlog::set_level(spdlog::level::from_str(level));
  return c;
}

}  // namespace followd::app
