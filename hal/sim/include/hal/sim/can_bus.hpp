// SPDX-License-Identifier: Apache-2.0
#pragma once
// An in-memory CAN bus: every endpoint receives what the others send (not
// its own frames, as a SocketCAN socket by default). Thread-safe; each
// endpoint has a bounded receive queue (overflow drops the frame and counts,
// as a socket receive buffer would). Used by tests and `--simulate`.
#include <array>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "hal/linux/can_transport.hpp"

namespace followd::hal::sim {

class CanBus {
 public:
  class Endpoint;
  /// A new endpoint attached to the bus; valid while the bus lives.
  [[nodiscard]] std::unique_ptr<Endpoint> attach();
  /// Frames dropped on all endpoints because a receive queue was full.
  [[nodiscard]] std::uint64_t dropped() const;

 private:
  void deliver(const Endpoint* from, const can::Frame& f);
  void detach(Endpoint* e);
  mutable std::mutex mutex_;
  std::vector<Endpoint*> endpoints_;
  std::uint64_t dropped_ = 0;
  friend class Endpoint;
};

class CanBus::Endpoint final : public can::Transport {
 public:
  explicit Endpoint(CanBus& bus) : bus_(bus) {}
  ~Endpoint() override;
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;
  Status send(const can::Frame& f) override;
  Status receive(can::Frame& out, core::Duration timeout) override;

 private:
  friend class CanBus;
  static constexpr std::size_t kQueue = 512;
  CanBus& bus_;
  std::condition_variable cv_;
  std::array<can::Frame, kQueue> ring_{};
  std::size_t head_ = 0;  // next to read (guarded by bus_.mutex_)
  std::size_t count_ = 0;
};

}  // namespace followd::hal::sim
