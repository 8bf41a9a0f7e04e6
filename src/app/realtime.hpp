// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon's one decision on real time. Everything it asked the kernel for
// is added here as it comes in: the memory lock, its pipeline threads and
// the threads its devices run themselves (hal::Lifecycle::thread_reports,
// e.g. the CANopen master's fl-canopen). daemon.require_realtime then says
// whether any refusal stops the start-up or was a warning.
//
//   RealtimeGrants rt;
//   rt.add(core::lock_all_memory());
//   for (const auto& r : drive.thread_reports()) rt.add(r);
//   if (!rt.may_start(params.require_realtime)) return 1;   // logged why
#include <string>
#include <vector>

#include "core/rt_thread.hpp"

namespace followd::app {

class RealtimeGrants {
 public:
  /// Logs what was granted (info) or refused (warning).
  void add(const core::MemoryLockReport& lock);
  void add(const core::RtReport& thread);

  /// One line per refusal (the report's own summary), in the order added.
  [[nodiscard]] const std::vector<std::string>& refused() const noexcept { return refused_; }
  /// False when `require_realtime` and anything was refused (logs an error
  /// naming each refusal); true otherwise.
  [[nodiscard]] bool may_start(bool require_realtime) const;

 private:
  std::vector<std::string> refused_;
};

}  // namespace followd::app
