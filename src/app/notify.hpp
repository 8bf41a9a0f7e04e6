// SPDX-License-Identifier: Apache-2.0
#pragma once
// systemd notification (libsystemd sd_notify): READY=1, WATCHDOG=1,
// STATUS=, STOPPING=1. Every call is a no-op without $NOTIFY_SOCKET, so the
// daemon runs the same under systemd, a test harness or a terminal.
#include <chrono>
#include <string_view>

namespace followd::app {

class Notifier {
 public:
  Notifier();
  void ready(std::string_view status);
  void status(std::string_view status);
  void watchdog();
  void stopping(std::string_view status);
  /// WatchdogSec from the service manager; zero when the watchdog is off.
  [[nodiscard]] std::chrono::microseconds watchdog_interval() const noexcept { return watchdog_; }

 private:
  std::chrono::microseconds watchdog_{0};
};

}  // namespace followd::app
