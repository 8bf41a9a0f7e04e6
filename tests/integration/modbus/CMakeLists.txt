# SPDX-License-Identifier: Apache-2.0
# libmodbus on both ends of a real pty pair: ModbusDrive against ModbusSlaveSim.
followd_test(test_modbus_pty integration SERIAL SOURCES test_modbus_pty.cpp
  LIBS followd::hal_linux followd::hal_sim)
