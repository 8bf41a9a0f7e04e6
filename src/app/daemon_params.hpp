// SPDX-License-Identifier: Apache-2.0
#pragma once
// Settings of the daemon process itself (threads, control socket, logging).
#include <string>

#include "core/fields.hpp"

namespace followd::app {

struct DaemonParams {
  std::string log_level = "info";                      ///< trace|debug|info|warn|error
  std::string control_socket = "/run/followd/control.sock";
  bool require_realtime = false;  ///< fail start-up when SCHED_FIFO/mlockall are refused
};

void describe(core::FieldVisitor& f, DaemonParams& p);

}  // namespace followd::app
