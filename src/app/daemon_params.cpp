// SPDX-License-Identifier: Apache-2.0
#include "app/daemon_params.hpp"

#include <algorithm>
#include <array>

namespace followd::app {
namespace {
constexpr std::array<std::string_view, 4> kThreadNames{"fl-capture", "fl-vision", "fl-servo", "fl-range"};
}  // namespace

core::ThreadSpec ThreadTableEntry::spec() const {
  return {name, policy == "fifo" ? core::SchedPolicy::kFifo : core::SchedPolicy::kOther, priority, cpu,
          rate_hz};
}

const ThreadTableEntry* DaemonParams::thread(std::string_view name) const {
  for (const auto& t : threads)
    if (t.name == name) return &t;
  return nullptr;
}

double DaemonParams::range_period_s() const {
  const ThreadTableEntry* r = thread("fl-range");
  return 1.0 / (r != nullptr && r->rate_hz > 0 ? r->rate_hz : 20.0);
}

void describe(core::FieldVisitor& f, ThreadTableEntry& p) {
  f.choice("name", p.name, {"fl-capture", "fl-vision", "fl-servo", "fl-range"}, "thread");
  f.choice("policy", p.policy, {"other", "fifo"}, "scheduling policy (fifo = SCHED_FIFO, tried)");
  f.integer("priority", p.priority, {0, 99}, "1", "SCHED_FIFO priority (policy = fifo)");
  f.integer("cpu", p.cpu, {-1, 1023}, "1", "CPU to pin the thread to, -1 = any");
  f.real("rate_hz", p.rate_hz, {0.0, 2000.0}, "Hz", "loop rate (fl-servo, fl-range), 0 = event-driven");
  f.check(p.policy != "fifo" || p.priority >= 1, "priority", "SCHED_FIFO needs a priority of 1..99");
}

void describe(core::FieldVisitor& f, DaemonParams& p) {
  f.choice("log_level", p.log_level, {"trace", "debug", "info", "warn", "error"}, "log verbosity");
  f.text("control_socket", p.control_socket, "Unix socket of the control interface", true);
  f.boolean("require_realtime", p.require_realtime,
            "exit at start-up when SCHED_FIFO, CPU pinning or mlockall is refused, for the pipeline's "
            "threads and the devices' own (fl-canopen) alike (else warn and continue)");
  f.boolean("lock_memory", p.lock_memory, "mlockall at start-up so page faults cannot stall the loops");
  f.integer("heartbeat_timeout_ms", p.heartbeat_timeout_ms, {50, 60000}, "ms",
            "a thread silent this long stops the systemd watchdog pings");
  f.integer("shutdown_timeout_ms", p.shutdown_timeout_ms, {0, 60000}, "ms",
            "on SIGTERM: longest wait for the drives to report rest before deactivating");
  f.real("rest_velocity_rad_s", p.rest_velocity_rad_s, {0.0, 10.0}, "rad/s",
         "wheel speed below which a drive counts as at rest (shutdown confirmation)");
  f.real("status_interval_s", p.status_interval_s, {0.1, 60.0}, "s",
         "period of sd_notify STATUS= updates and of the rate estimates");
  f.list("threads", "the thread table: one entry per pipeline thread", p.threads,
         [](core::FieldVisitor& s, ThreadTableEntry& t) { describe(s, t); });
  for (std::string_view name : kThreadNames) {
    const auto n = std::count_if(p.threads.begin(), p.threads.end(),
                                 [&](const ThreadTableEntry& t) { return t.name == name; });
    f.check(n == 1, "threads",
            "every pipeline thread (fl-capture, fl-vision, fl-servo, fl-range) "
            "must appear exactly once");
    if (n != 1) break;
  }
  const ThreadTableEntry* servo = p.thread("fl-servo");
  const ThreadTableEntry* range = p.thread("fl-range");
  f.check(servo == nullptr || servo->rate_hz >= 1.0, "threads", "fl-servo needs rate_hz >= 1");
  f.check(range == nullptr || range->rate_hz >= 0.5, "threads", "fl-range needs rate_hz >= 0.5");
}

}  // namespace followd::app
