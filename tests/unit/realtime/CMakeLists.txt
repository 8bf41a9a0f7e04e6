# SPDX-License-Identifier: Apache-2.0
# daemon.require_realtime: the one decision (app/realtime.hpp) over every
# thread, including the CANopen master's fl-canopen with a real refusal.
followd_test(test_realtime unit SOURCES test_realtime.cpp LIBS followd::app)
