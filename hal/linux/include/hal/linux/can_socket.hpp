// SPDX-License-Identifier: Apache-2.0
#pragma once
// SocketCAN raw socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to one interface.
#include <string>

#include "hal/linux/can_transport.hpp"

namespace followd::hal::can {

class SocketCan final : public Transport {
 public:
  SocketCan() = default;
  ~SocketCan() override;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  /// Opens and binds to `ifname` with error frames enabled. On failure returns
  /// kUnavailable and `error` says why (no AF_CAN, no such interface, ...).
  Status open(const std::string& ifname, std::string& error);
  void close();
  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }

  Status send(const Frame& f) override;
  /// Uses SO_RCVTIMEO (set again only when `timeout` changes).
  Status receive(Frame& out, core::Duration timeout) override;

  /// True when the kernel knows an interface of that name (it may still lack CAN).
  [[nodiscard]] static bool interface_exists(const std::string& ifname);

 private:
  int fd_ = -1;
  core::Duration rcv_timeout_{-1};
};

}  // namespace followd::hal::can
