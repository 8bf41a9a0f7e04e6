// SPDX-License-Identifier: Apache-2.0
#pragma once
// Real time is opportunistic: a thread asks for its name, CPU and scheduling
// policy, and gets a report of what the kernel granted. The caller decides
// whether a refusal is fatal (daemon.require_realtime) or a warning.
//
//   core::ThreadSpec spec{"fl-servo", core::SchedPolicy::kFifo, 80, 1, 100.0};
//   const core::RtReport r = core::apply_to_current_thread(spec);  // on that thread
//   if (!r.ok()) spdlog::warn("{}", r.summary());
//
// Replay and tests never call these (they run unprivileged and deterministic).
#include <string>

namespace followd::core {

enum class SchedPolicy { kOther, kFifo };

struct ThreadSpec {
  std::string name;  ///< <= 15 characters (kernel limit), "fl-*"
  SchedPolicy policy = SchedPolicy::kOther;
  int priority = 0;      ///< SCHED_FIFO priority 1..99 (ignored for kOther)
  int cpu = -1;          ///< CPU to pin to, -1 = any
  double rate_hz = 0.0;  ///< loop rate for periodic threads, 0 = event-driven
};

struct RtReport {
  bool name_ok = true;
  bool affinity_ok = true;
  bool policy_ok = true;
  std::string summary;  ///< one line: what was asked, granted, refused (errno text)
  [[nodiscard]] bool ok() const noexcept { return name_ok && affinity_ok && policy_ok; }
};

/// Names, pins and schedules the calling thread. Not real-time (formats text).
[[nodiscard]] RtReport apply_to_current_thread(const ThreadSpec& spec);

struct MemoryLockReport {
  bool ok = false;
  std::string summary;
};
/// mlockall(MCL_CURRENT | MCL_FUTURE) so page faults cannot stall the loops.
[[nodiscard]] MemoryLockReport lock_all_memory();

}  // namespace followd::core
