// SPDX-License-Identifier: Apache-2.0
#pragma once
// A CAN transport: send and receive classic CAN frames. SocketCAN
// (can_socket.hpp) on the robot, the in-memory bus (hal/sim/can_bus.hpp) in
// tests and --simulate; fault-injecting decorators sit in between.
#include <array>
#include <cstdint>

#include "core/time.hpp"
#include "hal/status.hpp"

namespace followd::hal::can {

/// One classic CAN 2.0 frame (11-bit ids are all CANopen needs).
struct Frame {
  std::uint32_t id = 0;  ///< 11-bit identifier (29-bit when `extended`)
  std::uint8_t len = 0;  ///< data length 0..8
  std::array<std::uint8_t, 8> data{};
  bool extended = false;
  bool rtr = false;         ///< remote transmission request
  bool error = false;       ///< controller error frame (id holds CAN_ERR_* class bits)
  core::Timestamp stamp{};  ///< receive time (CLOCK_MONOTONIC), set by the transport
};

class Transport {
 public:
  virtual ~Transport() = default;
  /// Queues one frame for transmission. Does not block: a full transmit queue
  /// is kBusError. Real-time safe.
  virtual Status send(const Frame& f) = 0;
  /// Waits up to `timeout` (0 = poll) for the next frame. kTimeout when none
  /// came, kBusError when the transport failed.
  virtual Status receive(Frame& out, core::Duration timeout) = 0;
};

}  // namespace followd::hal::can
