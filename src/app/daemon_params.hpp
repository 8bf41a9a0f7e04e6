// SPDX-License-Identifier: Apache-2.0
#pragma once
// Settings of the daemon process itself: the thread table, control socket,
// watchdog, shutdown and logging.
#include <string>
#include <vector>

#include "core/fields.hpp"
#include "core/rt_thread.hpp"

namespace followd::app {

/// One row of the thread table (architecture.md convention 8).
struct ThreadTableEntry {
  std::string name;              ///< fl-capture | fl-vision | fl-servo | fl-range
  std::string policy = "other";  ///< other | fifo
  int priority = 0;              ///< SCHED_FIFO priority 1..99
  int cpu = -1;                  ///< CPU to pin to, -1 = any
  double rate_hz = 0.0;          ///< loop rate (fl-servo, fl-range); 0 = event-driven

  [[nodiscard]] core::ThreadSpec spec() const;
};

struct DaemonParams {
  std::string log_level = "info";  ///< trace|debug|info|warn|error
  std::string control_socket = "/run/followd/control.sock";
  bool require_realtime =
      false;  ///< fail start-up when SCHED_FIFO/mlockall are refused (any thread, app/realtime.hpp)
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) at start-up (run only)
  /// Defaults: the servo loop on CPU 1 at the top priority, capture and range
  /// below it, vision (the heavy, variable work) on CPU 0 under SCHED_OTHER.
  std::vector<ThreadTableEntry> threads{
      {"fl-capture", "fifo", 60, 0, 0.0},
      {"fl-vision", "other", 0, 0, 0.0},
      {"fl-servo", "fifo", 80, 1, 100.0},
      {"fl-range", "fifo", 50, 1, 20.0},
  };
  int heartbeat_timeout_ms = 500;     ///< a thread not beating for this long stops WATCHDOG=1
  int shutdown_timeout_ms = 1000;     ///< longest wait for the drives to confirm zero on exit
  double rest_velocity_rad_s = 0.05;  ///< |wheel speed| below this counts as at rest
  double status_interval_s = 1.0;     ///< sd_notify STATUS= and rate estimation period

  /// The table row named `name` (nullptr when absent).
  [[nodiscard]] const ThreadTableEntry* thread(std::string_view name) const;
  /// fl-range's cycle (one ping of one sensor each): 1 / its rate_hz, 20 Hz
  /// without a row.
  [[nodiscard]] double range_period_s() const;
};

void describe(core::FieldVisitor& f, ThreadTableEntry& p);
void describe(core::FieldVisitor& f, DaemonParams& p);

}  // namespace followd::app
