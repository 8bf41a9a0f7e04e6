# SPDX-License-Identifier: Apache-2.0
followd_test(test_servo_maths unit SOURCES test_servo_maths.cpp LIBS followd::servo)
