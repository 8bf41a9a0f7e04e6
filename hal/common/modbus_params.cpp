// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <cmath>

#include "hal/modbus_registers.hpp"
#include "hal/params.hpp"

namespace followd::hal {

void describe(core::FieldVisitor& f, ModbusRegisterMap& p) {
  constexpr core::Range<std::int64_t> kAddress{0, 0xFFFF};
  constexpr core::Range<std::int64_t> kValue{0, 0xFFFF};
  f.integer("control_mode", p.control_mode, kAddress, "register",
            "operating-mode holding register (ZLAC8015D 0x200D)");
  f.integer("control_word", p.control_word, kAddress, "register",
            "control-word holding register (ZLAC8015D 0x200E)");
  f.integer("target_rpm_left", p.target_rpm_left, kAddress, "register",
            "left target speed (signed rpm); the right one is the next register, both written at once "
            "(ZLAC8015D 0x2088)");
  f.integer("feedback_block", p.feedback_block, kAddress, "register",
            "first of 8 registers read at once: fault L, fault R, position L hi/lo, position R hi/lo, speed "
            "L, speed R (ZLAC8015D 0x20A5)");
  f.integer("mode_velocity", p.mode_velocity, kValue, "1", "control_mode value selecting velocity mode");
  f.integer("cmd_enable", p.cmd_enable, kValue, "1", "control_word value: enable");
  f.integer("cmd_stop", p.cmd_stop, kValue, "1", "control_word value: stop");
  f.integer("cmd_clear_fault", p.cmd_clear_fault, kValue, "1", "control_word value: clear fault");
}

void describe(core::FieldVisitor& f, ModbusParams& p) {
  f.text("serial_port", p.serial_port, "RS-485 serial device", true);
  f.integer("baud", p.baud, {1200, 921600}, "bit/s", "serial bit rate");
  f.choice("parity", p.parity, {"N", "E", "O"}, "serial parity (8 data bits, 1 stop bit)");
  f.integer("slave_id", p.slave_id, {1, 247}, "1", "Modbus slave address of the driver");
  f.integer("response_timeout_ms", p.response_timeout_ms, {5, 500}, "ms",
            "reply time-out per request (set explicitly: libmodbus defaults to 500 ms, far too long for a "
            "100 Hz loop)");
  f.integer("max_consecutive_failures", p.max_consecutive_failures, {1, 100}, "1",
            "failed transactions in a row (time-out, CRC, exception) before the drive is declared faulted");
  f.integer("cycle_ms", p.cycle_ms, {2, 1000}, "ms",
            "bus cycle of the fl-modbus thread: one target write and one feedback read");
  f.integer("command_timeout_ms", p.command_timeout_ms, {10, 10'000}, "ms",
            "when command() has not been called for this long the bus thread sends 0 rpm (a stalled servo "
            "loop stops the wheels)");
  f.real("actual_rpm_per_count", p.actual_rpm_per_count, {1e-6, 100.0}, "rpm",
         "scale of the actual-speed registers (ZLAC8015D: 0.1 rpm)");
  f.integer("counts_per_rev", p.counts_per_rev, {1, 1'000'000}, "1", "encoder counts per wheel revolution");
  f.real("max_rpm", p.max_rpm, {1.0, 3000.0}, "rpm", "wheel commands are clamped to +-max_rpm");
  f.boolean("invert_left", p.invert_left, "left motor turns backwards for a positive command");
  f.boolean("invert_right", p.invert_right,
            "right motor turns backwards for a positive command (mirrored mounting)");
  f.table("registers", "register map of the dual-channel driver (ZLAC8015D class)",
          [&](core::FieldVisitor& s) { describe(s, p.registers); });
  f.check(p.registers.feedback_block + 8 <= 0x10000, "registers", "feedback block runs past register 0xFFFF");
}

}  // namespace followd::hal

namespace followd::hal::modbus {

namespace {

std::int16_t encode_side(double omega_rad_s, bool inverted, double max_rpm) noexcept {
  if (!std::isfinite(omega_rad_s)) return 0;
  const double limit = std::min(max_rpm, 32767.0);
  double rpm = std::clamp(rad_s_to_rpm(omega_rad_s), -limit, limit);
  if (inverted) rpm = -rpm;
  return static_cast<std::int16_t>(std::lround(rpm));
}

WheelState decode_side(std::uint16_t fault, std::uint16_t pos_hi, std::uint16_t pos_lo, std::uint16_t speed,
                       bool inverted, const ModbusParams& p) noexcept {
  const double sign = inverted ? -1.0 : 1.0;
  WheelState w;
  w.velocity_rad_s = sign * rpm_to_rad_s(to_signed(speed) * p.actual_rpm_per_count);
  w.position_rad = sign * 2.0 * 3.14159265358979323846 * join_counts(pos_hi, pos_lo) / p.counts_per_rev;
  w.fault_code = fault;
  w.fault = fault != 0;
  return w;
}

}  // namespace

TargetRegisters encode_targets(const core::WheelCommand& cmd, const ModbusParams& p) noexcept {
  return {to_register(encode_side(cmd.left_rad_s, p.invert_left, p.max_rpm)),
          to_register(encode_side(cmd.right_rad_s, p.invert_right, p.max_rpm))};
}

void decode_feedback(std::span<const std::uint16_t, kFeedbackRegisterCount> r, const ModbusParams& p,
                     DriveFeedback& out) noexcept {
  out.left =
      decode_side(r[kFaultLeft], r[kPositionLeftHigh], r[kPositionLeftLow], r[kSpeedLeft], p.invert_left, p);
  out.right = decode_side(r[kFaultRight], r[kPositionRightHigh], r[kPositionRightLow], r[kSpeedRight],
                          p.invert_right, p);
}

}  // namespace followd::hal::modbus
