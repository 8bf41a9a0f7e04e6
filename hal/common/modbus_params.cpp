// SPDX-License-Identifier: Apache-2.0
#include "hal/params.hpp"

namespace followd::hal {

void describe(core::FieldVisitor& f, ModbusParams& p) {
  f.text("serial_port", p.serial_port, "RS-485 serial device", true);
  f.integer("baud", p.baud, {1200, 921600}, "bit/s", "serial bit rate");
  f.integer("slave_id", p.slave_id, {1, 247}, "1", "Modbus slave address of the driver");
}

}  // namespace followd::hal
