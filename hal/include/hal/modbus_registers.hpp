// SPDX-License-Identifier: Apache-2.0
#pragma once
// Register encoding of the dual-channel hub-motor driver (ZLAC8015D class),
// shared by the libmodbus driver (hal/linux/modbus_drive) and the slave
// simulator (hal/sim/modbus_slave). Pure functions: tested and fuzzed without
// a serial line.
//
// Targets: two signed 16-bit rpm registers (left, right) written in one
// request (function 0x10). Feedback: one read (function 0x03) of 8 registers
// from registers.feedback_block, laid out as FeedbackRegister says.
#include <array>
#include <cstdint>
#include <span>

#include "core/geometry.hpp"
#include "hal/drive.hpp"
#include "hal/params.hpp"

namespace followd::hal::modbus {

enum FeedbackRegister : std::size_t {
  kFaultLeft = 0,
  kFaultRight = 1,
  kPositionLeftHigh = 2,
  kPositionLeftLow = 3,
  kPositionRightHigh = 4,
  kPositionRightLow = 5,
  kSpeedLeft = 6,  ///< signed, actual_rpm_per_count rpm per count
  kSpeedRight = 7,
  kFeedbackRegisterCount = 8,
};

using FeedbackBlock = std::array<std::uint16_t, kFeedbackRegisterCount>;

struct TargetRegisters {
  std::uint16_t left = 0;  ///< signed rpm as two's complement
  std::uint16_t right = 0;
};

[[nodiscard]] constexpr double rad_s_to_rpm(double w) noexcept {
  return w * 60.0 / (2.0 * 3.14159265358979323846);
}
[[nodiscard]] constexpr double rpm_to_rad_s(double rpm) noexcept {
  return rpm * 2.0 * 3.14159265358979323846 / 60.0;
}

/// Wheel command (rad/s, positive forward) to target registers in motor
/// direction: clamped to +-max_rpm, rounded to whole rpm, inverted per side.
/// A non-finite command encodes as 0 rpm: garbage never moves a motor.
[[nodiscard]] TargetRegisters encode_targets(const core::WheelCommand& cmd, const ModbusParams& p) noexcept;

/// Feedback block to wheel states (rad/s, rad, fault words), undoing the
/// per-side inversion. Any register values decode to finite numbers.
void decode_feedback(std::span<const std::uint16_t, kFeedbackRegisterCount> regs, const ModbusParams& p,
                     DriveFeedback& out) noexcept;

/// Two's complement helpers for 16- and 32-bit register values.
[[nodiscard]] constexpr std::int16_t to_signed(std::uint16_t r) noexcept {
  return static_cast<std::int16_t>(r);
}
[[nodiscard]] constexpr std::uint16_t to_register(std::int16_t v) noexcept {
  return static_cast<std::uint16_t>(v);
}
[[nodiscard]] constexpr std::int32_t join_counts(std::uint16_t high, std::uint16_t low) noexcept {
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(high) << 16U) | low);
}

}  // namespace followd::hal::modbus
