// SPDX-License-Identifier: Apache-2.0
#include "hal/params.hpp"

namespace followd::hal {

void describe(core::FieldVisitor& f, ModbusRegisterMap& p) {
  constexpr core::Range<std::int64_t> kAddress{0, 0xFFFF};
  constexpr core::Range<std::int64_t> kValue{0, 0xFFFF};
  f.integer("control_mode", p.control_mode, kAddress, "register", "operating-mode holding register (ZLAC8015D 0x200D)");
  f.integer("control_word", p.control_word, kAddress, "register", "control-word holding register (ZLAC8015D 0x200E)");
  f.integer("target_rpm_left", p.target_rpm_left, kAddress, "register",
            "left target speed (signed rpm); the right one is the next register, both written at once (ZLAC8015D 0x2088)");
  f.integer("feedback_block", p.feedback_block, kAddress, "register",
            "first of 8 registers read at once: fault L, fault R, position L hi/lo, position R hi/lo, speed L, speed R (ZLAC8015D 0x20A5)");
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
            "reply time-out per request (set explicitly: libmodbus defaults to 500 ms, far too long for a 100 Hz loop)");
  f.integer("max_consecutive_failures", p.max_consecutive_failures, {1, 100}, "1",
            "failed transactions in a row (time-out, CRC, exception) before the drive is declared faulted");
  f.real("actual_rpm_per_count", p.actual_rpm_per_count, {1e-6, 100.0}, "rpm",
         "scale of the actual-speed registers (ZLAC8015D: 0.1 rpm)");
  f.integer("counts_per_rev", p.counts_per_rev, {1, 1'000'000}, "1", "encoder counts per wheel revolution");
  f.real("max_rpm", p.max_rpm, {1.0, 3000.0}, "rpm", "wheel commands are clamped to +-max_rpm");
  f.boolean("left_inverted", p.left_inverted, "left motor turns backwards for a positive command");
  f.boolean("right_inverted", p.right_inverted, "right motor turns backwards for a positive command (mirrored mounting)");
  f.table("registers", "register map of the dual-channel driver (ZLAC8015D class)",
          [&](core::FieldVisitor& s) { describe(s, p.registers); });
  f.check(p.registers.feedback_block + 8 <= 0x10000, "registers", "feedback block runs past register 0xFFFF");
}

}  // namespace followd::hal
