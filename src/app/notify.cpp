// SPDX-License-Identifier: Apache-2.0
#include "app/notify.hpp"

#include <string>

#include <systemd/sd-daemon.h>

namespace followd::app {

Notifier::Notifier() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_ = std::chrono::microseconds(usec);
}

void Notifier::ready(std::string_view s) {
  (void)sd_notify(0, ("READY=1\nSTATUS=" + std::string(s)).c_str());
}
void Notifier::status(std::string_view s) { (void)sd_notify(0, ("STATUS=" + std::string(s)).c_str()); }
void Notifier::watchdog() { (void)sd_notify(0, "WATCHDOG=1"); }
void Notifier::stopping(std::string_view s) {
  (void)sd_notify(0, ("STOPPING=1\nSTATUS=" + std::string(s)).c_str());
}

}  // namespace followd::app
