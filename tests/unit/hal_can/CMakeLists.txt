# SPDX-License-Identifier: Apache-2.0
followd_test(test_hal_can unit
  SOURCES test_canopen_protocol.cpp test_can_bus.cpp test_cia402_sim.cpp test_canopen_drive.cpp
          test_can_fuzz.cpp
  LIBS followd::hal_linux followd::hal_sim)
