// SPDX-License-Identifier: Apache-2.0
#pragma once
// Status codes returned on the real-time path (never exceptions).
#include <cstdint>
#include <string_view>

namespace followd::hal {

enum class [[nodiscard]] Status : std::uint8_t{
    kOk,
    kNotActive,    ///< call needs the activated state (lifecycle)
    kTimeout,      ///< no answer in time
    kBusError,     ///< transport failed (socket, serial)
    kDeviceFault,  ///< the device reports a fault
    kInvalid,      ///< argument or reply out of range
    kNoData,       ///< nothing new available (non-blocking reads)
    kUnavailable,  ///< device absent or vanished
};

[[nodiscard]] constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kNotActive:
      return "not-active";
    case Status::kTimeout:
      return "timeout";
    case Status::kBusError:
      return "bus-error";
    case Status::kDeviceFault:
      return "device-fault";
    case Status::kInvalid:
      return "invalid";
    case Status::kNoData:
      return "no-data";
    case Status::kUnavailable:
      return "unavailable";
  }
  return "?";
}

}  // namespace followd::hal
