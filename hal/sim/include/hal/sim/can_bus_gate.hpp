// SPDX-License-Identifier: Apache-2.0
#pragma once
// Fault injection between a CAN user and its transport: cut what it sends
// (a master whose process hung: no heartbeat, no commands) or what it
// receives (bus silence as seen by the master). Works on any transport, so
// the bench can inject the same faults on a real bus.
#include <atomic>
#include <cstdint>

#include "hal/linux/can_transport.hpp"

namespace followd::hal::sim {

class CanBusGate final : public can::Transport {
 public:
  explicit CanBusGate(can::Transport& inner) : inner_(inner) {}
  /// true: frames sent through the gate are silently dropped.
  void cut_transmit(bool cut) noexcept { tx_cut_.store(cut); }
  /// true: frames arriving are read and dropped; receive() times out.
  void cut_receive(bool cut) noexcept { rx_cut_.store(cut); }
  /// The next `count` sends of frames with COB-ID `cob_id` are refused with
  /// kBusError and not sent, as a full transmit queue refuses them.
  void refuse_sends(std::uint32_t cob_id, int count) noexcept {
    refused_id_.store(cob_id);
    refusals_left_.store(count);
  }

  Status send(const can::Frame& f) override;
  Status receive(can::Frame& out, core::Duration timeout) override;

 private:
  can::Transport& inner_;
  std::atomic<bool> tx_cut_{false};
  std::atomic<bool> rx_cut_{false};
  std::atomic<std::uint32_t> refused_id_{0};
  std::atomic<int> refusals_left_{0};
};

}  // namespace followd::hal::sim
