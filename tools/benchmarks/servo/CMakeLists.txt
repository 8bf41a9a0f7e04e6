# SPDX-License-Identifier: Apache-2.0
followd_executable(bench_servo SOURCES bench_servo_step.cpp
  LIBS followd::servo benchmark::benchmark benchmark::benchmark_main)
