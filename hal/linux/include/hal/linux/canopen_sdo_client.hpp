// SPDX-License-Identifier: Apache-2.0
#pragma once
// Expedited SDO client (CiA 301): one request in flight at a time. A caller
// blocks in upload()/download() while the owner's receive thread hands every
// frame to on_frame(). Configuration-time only (blocks up to the time-out).
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "hal/linux/can_transport.hpp"
#include "hal/linux/canopen_protocol.hpp"

namespace followd::hal::canopen {

class SdoClient {
 public:
  SdoClient(can::Transport& bus, core::Duration timeout) : bus_(bus), timeout_(timeout) {}

  /// Reads object index:sub of `node`. kTimeout (and an abort 0x05040000
  /// sent to the server) without an answer, kDeviceFault when the server
  /// aborted, kInvalid for a reply to something else. See last_error().
  Status upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t& value);
  /// Writes `size` bytes (1, 2 or 4) of `value` to index:sub of `node`.
  Status download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                  std::uint8_t size);
  /// The receive thread's hook: true when `f` was the awaited SDO reply.
  bool on_frame(const can::Frame& f);

  /// "node 1 0x6060:00 download: SDO abort 0x06090030 (invalid value ...)".
  [[nodiscard]] std::string last_error() const;
  /// Abort code of the last failed transfer (0 when it timed out or succeeded).
  [[nodiscard]] std::uint32_t last_abort_code() const;

 private:
  Status transfer(std::uint8_t node, const SdoMessage& request, SdoMessage& reply);

  can::Transport& bus_;
  const core::Duration timeout_;
  std::mutex call_mutex_;  // one transfer at a time
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::uint8_t awaited_node_ = 0;  // 0: nothing in flight
  std::optional<SdoMessage> reply_;
  std::string last_error_;
  std::uint32_t last_abort_ = 0;
};

}  // namespace followd::hal::canopen
