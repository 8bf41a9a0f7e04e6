// SPDX-License-Identifier: Apache-2.0
#include "hal/linux/can_socket.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace followd::hal::can {

SocketCan::~SocketCan() { close(); }

void SocketCan::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SocketCan::interface_exists(const std::string& ifname) { return if_nametoindex(ifname.c_str()) != 0; }

Status SocketCan::open(const std::string& ifname, std::string& error) {
  close();
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    error = "CAN interface name '" + ifname + "' is empty or too long";
    return Status::kInvalid;
  }
  const unsigned index = if_nametoindex(ifname.c_str());
  if (index == 0) {
    error = "no network interface '" + ifname + "' (ip link add dev " + ifname + " type vcan?)";
    return Status::kUnavailable;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    error = std::string("socket(PF_CAN, SOCK_RAW, CAN_RAW): ") + std::strerror(errno) +
            " (kernel without CAN support? modprobe can-raw)";
    return Status::kUnavailable;
  }
  // Controller errors (bus-off, error passive, lost arbitration...) arrive as
  // error frames so the master can stop the motors on a broken bus.
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                                  CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) {
    error = std::string("setsockopt(CAN_RAW_ERR_FILTER): ") + std::strerror(errno);
    ::close(fd);
    return Status::kUnavailable;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    error = "bind to " + ifname + ": " + std::strerror(errno);
    ::close(fd);
    return Status::kUnavailable;
  }
  fd_ = fd;
  rcv_timeout_ = core::Duration{-1};
  return Status::kOk;
}

Status SocketCan::send(const Frame& f) {
  if (fd_ < 0) return Status::kNotActive;
  if (f.len > 8) return Status::kInvalid;
  can_frame raw{};
  raw.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr) raw.can_id |= CAN_RTR_FLAG;
  raw.len = f.len;
  std::memcpy(raw.data, f.data.data(), f.len);
  const ssize_t n = ::send(fd_, &raw, sizeof raw, MSG_DONTWAIT);
  return n == static_cast<ssize_t>(sizeof raw) ? Status::kOk : Status::kBusError;
}

Status SocketCan::receive(Frame& out, core::Duration timeout) {
  if (fd_ < 0) return Status::kNotActive;
  if (timeout != rcv_timeout_) {
    // SO_RCVTIMEO of {0, 0} means "block forever": poll with 1 us instead.
    const auto us =
        std::max<std::int64_t>(1, std::chrono::duration_cast<std::chrono::microseconds>(timeout).count());
    timeval tv{static_cast<time_t>(us / 1'000'000), static_cast<suseconds_t>(us % 1'000'000)};
    if (::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) return Status::kBusError;
    rcv_timeout_ = timeout;
  }
  can_frame raw{};
  const ssize_t n = ::recv(fd_, &raw, sizeof raw, 0);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return Status::kTimeout;
    return Status::kBusError;
  }
  if (n != static_cast<ssize_t>(sizeof raw) || raw.len > 8) return Status::kInvalid;
  out = Frame{};
  out.stamp = core::MonotonicClock::now();
  out.error = (raw.can_id & CAN_ERR_FLAG) != 0;
  out.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
  out.rtr = (raw.can_id & CAN_RTR_FLAG) != 0;
  out.id = raw.can_id & (out.error ? CAN_ERR_MASK : out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.len = raw.len;
  std::memcpy(out.data.data(), raw.data, raw.len);
  return Status::kOk;
}

}  // namespace followd::hal::can
