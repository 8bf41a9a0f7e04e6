// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "hal/modbus_registers.hpp"

using followd::core::WheelCommand;
using followd::hal::DriveFeedback;
using followd::hal::ModbusParams;
using namespace followd::hal::modbus;

TEST(ModbusCodec, targets_round_to_rpm_and_invert_the_mirrored_side) {
  ModbusParams p;  // invert_right = true, max 300 rpm
  // 2 rad/s = 19.099 rpm -> 19; right -1 rad/s = -9.549 rpm -> inverted +9.549 -> 10.
  const auto t = encode_targets({2.0, -1.0}, p);
  EXPECT_EQ(to_signed(t.left), 19);
  EXPECT_EQ(to_signed(t.right), 10);
}

TEST(ModbusCodec, targets_are_clamped_to_max_rpm) {
  ModbusParams p;
  p.max_rpm = 120.0;
  const auto t = encode_targets({1000.0, -1000.0}, p);
  EXPECT_EQ(to_signed(t.left), 120);
  EXPECT_EQ(to_signed(t.right), 120);  // -120 inverted
}

TEST(ModbusCodec, non_finite_commands_never_move_a_motor) {
  ModbusParams p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (WheelCommand c : {WheelCommand{nan, nan}, WheelCommand{inf, -inf}, WheelCommand{nan, inf}}) {
    const auto t = encode_targets(c, p);
    EXPECT_EQ(t.left, 0);
    EXPECT_EQ(t.right, 0);
  }
}

TEST(ModbusCodec, feedback_decodes_speed_position_and_faults) {
  ModbusParams p;  // 0.1 rpm per count, 4096 counts/rev, right inverted
  FeedbackBlock r{};
  r[kSpeedLeft] = to_register(100);    // 10.0 rpm = 1.0472 rad/s
  r[kSpeedRight] = to_register(-100);  // motor -10 rpm = robot +10 rpm
  r[kPositionLeftHigh] = 0x0000;
  r[kPositionLeftLow] = 4096;  // one revolution = 2 pi rad
  r[kPositionRightHigh] = 0xFFFF;
  r[kPositionRightLow] = 0xF000;  // -4096 counts, inverted: +2 pi
  r[kFaultRight] = 0x0004;
  DriveFeedback fb;
  decode_feedback(r, p, fb);
  EXPECT_NEAR(fb.left.velocity_rad_s, 1.0471976, 1e-6);
  EXPECT_NEAR(fb.right.velocity_rad_s, 1.0471976, 1e-6);
  EXPECT_NEAR(fb.left.position_rad, 2.0 * M_PI, 1e-9);
  EXPECT_NEAR(fb.right.position_rad, 2.0 * M_PI, 1e-9);
  EXPECT_FALSE(fb.left.fault);
  EXPECT_TRUE(fb.right.fault);
  EXPECT_EQ(fb.right.fault_code, 0x0004U);
}

TEST(ModbusCodec, seeded_fuzz_of_register_blocks_always_decodes_to_finite_bounded_values) {
  ModbusParams p;
  std::mt19937 rng(20261212);
  std::uniform_int_distribution<int> word(0, 0xFFFF);
  // Bounds: |speed| <= 32768 counts * 0.1 rpm = 3276.8 rpm = 343.1 rad/s;
  // |position| <= 2^31 counts / 4096 * 2 pi = 3.29e6 rad.
  const double max_speed = rpm_to_rad_s(32768 * p.actual_rpm_per_count) + 1e-9;
  const double max_position = 2147483648.0 / p.counts_per_rev * 2.0 * M_PI + 1e-6;
  for (int i = 0; i < 100'000; ++i) {
    FeedbackBlock r{};
    for (auto& x : r) x = static_cast<std::uint16_t>(word(rng));
    DriveFeedback fb;
    decode_feedback(r, p, fb);
    for (const auto* w : {&fb.left, &fb.right}) {
      ASSERT_TRUE(std::isfinite(w->velocity_rad_s) && std::isfinite(w->position_rad));
      ASSERT_LE(std::abs(w->velocity_rad_s), max_speed);
      ASSERT_LE(std::abs(w->position_rad), max_position);
    }
    ASSERT_EQ(fb.left.fault, r[kFaultLeft] != 0);
    ASSERT_EQ(fb.right.fault, r[kFaultRight] != 0);
  }
}

TEST(ModbusCodec, seeded_fuzz_of_commands_stays_within_max_rpm) {
  ModbusParams p;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-10.0, 10.0);
  std::uniform_int_distribution<int> sign(0, 1);
  for (int i = 0; i < 100'000; ++i) {
    const double l = (sign(rng) ? 1.0 : -1.0) * std::pow(10.0, exponent(rng));
    const double rr = (sign(rng) ? 1.0 : -1.0) * std::pow(10.0, exponent(rng));
    const auto t = encode_targets({l, rr}, p);
    ASSERT_LE(std::abs(to_signed(t.left)), 300);
    ASSERT_LE(std::abs(to_signed(t.right)), 300);
  }
}
