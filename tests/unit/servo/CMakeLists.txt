# SPDX-License-Identifier: Apache-2.0
followd_test(test_servo_maths unit SOURCES test_servo_maths.cpp LIBS followd::servo)
followd_test(test_servo_closed_loop unit SOURCES test_closed_loop.cpp LIBS followd::servo)
followd_test(test_servo_safety unit SOURCES test_servo_safety.cpp LIBS followd::servo)
followd_test(test_servo_avoidance unit SOURCES test_avoidance.cpp LIBS followd::servo)
followd_test(test_servo_framing unit SOURCES test_framing.cpp LIBS followd::servo)
followd_test(test_servo_trail unit SOURCES test_trail.cpp LIBS followd::servo)
# Its own binary: it replaces the global operator new to count allocations.
followd_test(test_servo_alloc unit SOURCES test_servo_alloc.cpp LIBS followd::servo)
followd_counting_allocator_test(test_servo_alloc)
