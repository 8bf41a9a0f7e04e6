// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/can_bus.hpp"

#include <algorithm>

namespace followd::hal::sim {

std::unique_ptr<CanBus::Endpoint> CanBus::attach() {
  auto e = std::make_unique<Endpoint>(*this);
  const std::lock_guard lock(mutex_);
  endpoints_.push_back(e.get());
  return e;
}

std::uint64_t CanBus::dropped() const {
  const std::lock_guard lock(mutex_);
  return dropped_;
}

void CanBus::detach(Endpoint* e) {
  const std::lock_guard lock(mutex_);
  endpoints_.erase(std::remove(endpoints_.begin(), endpoints_.end(), e), endpoints_.end());
}

void CanBus::deliver(const Endpoint* from, const can::Frame& f) {
  can::Frame stamped = f;
  stamped.stamp = core::MonotonicClock::now();
  const std::lock_guard lock(mutex_);
  for (Endpoint* e : endpoints_) {
    if (e == from) continue;
    if (e->count_ == Endpoint::kQueue) {
      ++dropped_;
      continue;
    }
    e->ring_[(e->head_ + e->count_) % Endpoint::kQueue] = stamped;
    ++e->count_;
    e->cv_.notify_one();
  }
}

CanBus::Endpoint::~Endpoint() { bus_.detach(this); }

Status CanBus::Endpoint::send(const can::Frame& f) {
  if (f.len > 8) return Status::kInvalid;
  bus_.deliver(this, f);
  return Status::kOk;
}

Status CanBus::Endpoint::receive(can::Frame& out, core::Duration timeout) {
  std::unique_lock lock(bus_.mutex_);
  if (!cv_.wait_for(lock, timeout, [&] { return count_ > 0; })) return Status::kTimeout;
  out = ring_[head_];
  head_ = (head_ + 1) % kQueue;
  --count_;
  return Status::kOk;
}

}  // namespace followd::hal::sim
