// SPDX-License-Identifier: Apache-2.0
#include "app/daemon_params.hpp"

namespace followd::app {

void describe(core::FieldVisitor& f, DaemonParams& p) {
  f.choice("log_level", p.log_level, {"trace", "debug", "info", "warn", "error"}, "log verbosity");
  f.text("control_socket", p.control_socket, "Unix socket of the control interface", true);
  f.boolean("require_realtime", p.require_realtime,
            "exit at start-up when SCHED_FIFO or mlockall is refused (else warn and continue)");
}

}  // namespace followd::app
