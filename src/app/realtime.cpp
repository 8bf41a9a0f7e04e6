// SPDX-License-Identifier: Apache-2.0
#include "app/realtime.hpp"

#include <spdlog/spdlog.h>

namespace followd::app {

void RealtimeGrants::add(const core::MemoryLockReport& lock) {
  if (lock.ok) {
    spdlog::info("{}", lock.summary);
    return;
  }
  spdlog::warn("{}", lock.summary);
  refused_.push_back(lock.summary);
}

void RealtimeGrants::add(const core::RtReport& thread) {
  if (thread.summary.empty()) return;  // nothing was asked
  if (thread.ok()) {
    spdlog::info("thread {}", thread.summary);
    return;
  }
  spdlog::warn("thread {}", thread.summary);
  refused_.push_back("thread " + thread.summary);
}

bool RealtimeGrants::may_start(bool require_realtime) const {
  if (refused_.empty()) return true;
  if (!require_realtime) {
    spdlog::warn("real time partly refused ({} item(s)); continuing: daemon.require_realtime = false",
                 refused_.size());
    return true;
  }
  for (const auto& r : refused_) spdlog::error("refused: {}", r);
  spdlog::error("daemon.require_realtime = true and real time was refused: stopping");
  return false;
}

}  // namespace followd::app
