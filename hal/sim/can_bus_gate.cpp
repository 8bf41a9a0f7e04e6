// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/can_bus_gate.hpp"

namespace followd::hal::sim {

Status CanBusGate::send(const can::Frame& f) {
  if (tx_cut_.load()) return Status::kOk;  // the sender cannot tell: that is the fault
  if (f.id == refused_id_.load()) {
    int left = refusals_left_.load();
    while (left > 0 && !refusals_left_.compare_exchange_weak(left, left - 1)) {
    }
    if (left > 0) return Status::kBusError;
  }
  return inner_.send(f);
}

Status CanBusGate::receive(can::Frame& out, core::Duration timeout) {
  const auto deadline = core::MonotonicClock::now() + timeout;
  for (;;) {
    const auto left = deadline - core::MonotonicClock::now();
    const Status s = inner_.receive(out, left > core::Duration::zero() ? left : core::Duration::zero());
    if (s != Status::kOk || !rx_cut_.load()) return s;
    if (core::MonotonicClock::now() >= deadline) return Status::kTimeout;
  }
}

}  // namespace followd::hal::sim
