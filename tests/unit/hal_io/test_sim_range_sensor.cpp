// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include "hal/sim/range_sensor.hpp"
#include "hal/sim/stepped_clock.hpp"

using namespace std::chrono_literals;
using followd::core::RangeReading;
using followd::hal::RangeParams;
using followd::hal::Status;
using followd::hal::UltrasonicSensorParams;
using followd::hal::sim::SimRangeSensor;
using followd::hal::sim::SteppedClock;

namespace {
RangeParams two_sensors() {
  RangeParams p;
  p.backend = "sim";
  p.sensors = {UltrasonicSensorParams{"left", "gpiochip0", 1, 2},
               UltrasonicSensorParams{"right", "gpiochip0", 3, 4}};
  p.sim_noise_std_m = 0.0;
  return p;
}
}  // namespace

TEST(SimRangeSensor, reports_the_plant_range_with_the_clock_stamp) {
  SteppedClock clock;
  // Obstacle 1.5 m ahead of sensor 0, 2.5 m of sensor 1.
  SimRangeSensor s(two_sensors(), clock, [](std::size_t i, followd::core::Timestamp) {
    return std::optional<double>(i == 0 ? 1.5 : 2.5);
  });
  ASSERT_EQ(s.configure(), Status::kOk);
  RangeReading r;
  EXPECT_EQ(s.measure(0, r), Status::kNotActive);
  ASSERT_EQ(s.activate(), Status::kOk);
  EXPECT_EQ(s.sensor_count(), 2U);
  clock.advance(20ms);
  ASSERT_EQ(s.measure(1, r), Status::kOk);
  EXPECT_TRUE(r.valid);
  EXPECT_DOUBLE_EQ(r.range_m, 2.5);
  EXPECT_EQ(r.sensor, 1);
  EXPECT_EQ(r.stamp, clock.now());
  EXPECT_EQ(s.measure(2, r), Status::kInvalid);
}

TEST(SimRangeSensor, nothing_in_range_is_a_valid_no_echo) {
  SteppedClock clock;
  auto p = two_sensors();
  SimRangeSensor s(p, clock, [](std::size_t i, followd::core::Timestamp) {
    return i == 0 ? std::optional<double>() : std::optional<double>(9.0);  // 9 m > max_range_m 4 m
  });
  ASSERT_EQ(s.configure(), Status::kOk);
  ASSERT_EQ(s.activate(), Status::kOk);
  RangeReading r;
  EXPECT_EQ(s.measure(0, r), Status::kOk);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(s.measure(1, r), Status::kOk);
  EXPECT_FALSE(r.valid);
}

TEST(SimRangeSensor, silent_sensor_is_reported_unavailable) {
  SteppedClock clock;
  SimRangeSensor s(two_sensors(), clock,
                   [](std::size_t, followd::core::Timestamp) { return std::optional<double>(1.0); });
  ASSERT_EQ(s.configure(), Status::kOk);
  ASSERT_EQ(s.activate(), Status::kOk);
  s.set_silent(1, true);
  RangeReading r;
  EXPECT_EQ(s.measure(1, r), Status::kUnavailable);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(s.measure(0, r), Status::kOk);  // the other sensor still works
  EXPECT_TRUE(r.valid);
}

TEST(SimRangeSensor, noise_is_seeded_and_median_stays_near_truth) {
  SteppedClock clock;
  auto p = two_sensors();
  p.sim_noise_std_m = 0.02;
  p.median_samples = 5;
  auto truth = [](std::size_t, followd::core::Timestamp) { return std::optional<double>(2.0); };
  SimRangeSensor a(p, clock, truth);
  SimRangeSensor b(p, clock, truth);
  ASSERT_EQ(a.configure(), Status::kOk);
  ASSERT_EQ(b.configure(), Status::kOk);
  ASSERT_EQ(a.activate(), Status::kOk);
  ASSERT_EQ(b.activate(), Status::kOk);
  bool any_noise = false;
  for (int k = 0; k < 50; ++k) {
    RangeReading ra;
    RangeReading rb;
    ASSERT_EQ(a.measure(0, ra), Status::kOk);
    ASSERT_EQ(b.measure(0, rb), Status::kOk);
    EXPECT_DOUBLE_EQ(ra.range_m, rb.range_m);  // same seed, same sequence
    // A median of 5 draws at sigma 2 cm lies within 5 sigma = 10 cm.
    EXPECT_NEAR(ra.range_m, 2.0, 0.10);
    any_noise = any_noise || ra.range_m != 2.0;
  }
  EXPECT_TRUE(any_noise);
}

TEST(SimRangeSensor, certain_echo_loss_gives_no_valid_reading) {
  SteppedClock clock;
  auto p = two_sensors();
  p.sim_no_echo_probability = 1.0;
  SimRangeSensor s(p, clock,
                   [](std::size_t, followd::core::Timestamp) { return std::optional<double>(1.0); });
  ASSERT_EQ(s.configure(), Status::kOk);
  ASSERT_EQ(s.activate(), Status::kOk);
  RangeReading r;
  EXPECT_EQ(s.measure(0, r), Status::kOk);
  EXPECT_FALSE(r.valid);
}

TEST(SimRangeSensor, each_sensor_draws_its_own_noise_whatever_the_others_do) {
  // Sensor 0 alone, and sensor 0 beside two others that ping in between:
  // the same readings (one generator for all used to interleave them, so a
  // second sensor re-ordered the first one's noise).
  SteppedClock clock;
  RangeParams one = two_sensors();
  one.sensors.resize(1);
  one.sim_noise_std_m = 0.05;
  one.median_samples = 1;
  RangeParams three = one;
  three.sensors = {one.sensors[0], UltrasonicSensorParams{"left", "gpiochip0", 3, 4},
                   UltrasonicSensorParams{"right", "gpiochip0", 5, 6}};
  auto truth = [](std::size_t, followd::core::Timestamp) { return std::optional<double>(2.0); };
  SimRangeSensor a(one, clock, truth);
  SimRangeSensor b(three, clock, truth);
  ASSERT_EQ(a.configure(), Status::kOk);
  ASSERT_EQ(b.configure(), Status::kOk);
  ASSERT_EQ(a.activate(), Status::kOk);
  ASSERT_EQ(b.activate(), Status::kOk);
  for (int k = 0; k < 20; ++k) {
    RangeReading ra;
    RangeReading rb;
    ASSERT_EQ(a.measure(0, ra), Status::kOk);
    ASSERT_EQ(b.measure(0, rb), Status::kOk);
    EXPECT_DOUBLE_EQ(ra.range_m, rb.range_m) << "ping " << k;
    for (std::size_t other = 1; other <= static_cast<std::size_t>(k % 3); ++other)
      ASSERT_EQ(b.measure(other, rb), Status::kOk);
  }
  // And the streams differ between sensors and between seeds.
  RangeReading r0;
  RangeReading r1;
  ASSERT_EQ(b.measure(1, r0), Status::kOk);
  ASSERT_EQ(b.measure(2, r1), Status::kOk);
  EXPECT_NE(r0.range_m, r1.range_m);
  RangeParams reseeded = one;
  reseeded.sim_seed = 2;
  SimRangeSensor c(reseeded, clock, truth);
  SimRangeSensor d(one, clock, truth);
  ASSERT_EQ(c.configure(), Status::kOk);
  ASSERT_EQ(d.configure(), Status::kOk);
  ASSERT_EQ(c.activate(), Status::kOk);
  ASSERT_EQ(d.activate(), Status::kOk);
  ASSERT_EQ(c.measure(0, r0), Status::kOk);
  ASSERT_EQ(d.measure(0, r1), Status::kOk);
  EXPECT_NE(r0.range_m, r1.range_m);
}

TEST(SimRangeSensor, one_ping_per_measure_and_the_reading_is_the_median_of_the_last_pings) {
  // As the GPIO backend (hal::PingWindow): a step in the truth shows once
  // most of the window's pings saw it, one ping per measure(). Firing
  // median_samples fresh pings per measure() showed it at once.
  SteppedClock clock;
  RangeParams p = two_sensors();
  p.median_samples = 3;
  double truth_m = 2.0;
  SimRangeSensor s(p, clock,
                   [&](std::size_t, followd::core::Timestamp) { return std::optional<double>(truth_m); });
  ASSERT_EQ(s.configure(), Status::kOk);
  ASSERT_EQ(s.activate(), Status::kOk);
  RangeReading r;
  for (int k = 0; k < 3; ++k) ASSERT_EQ(s.measure(0, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.range_m, 2.0);
  truth_m = 1.0;
  ASSERT_EQ(s.measure(0, r), Status::kOk);  // pings 2.0, 2.0, 1.0
  EXPECT_DOUBLE_EQ(r.range_m, 2.0);
  ASSERT_EQ(s.measure(1, r), Status::kOk);  // the other sensor's window is its own: 1.0 alone
  EXPECT_DOUBLE_EQ(r.range_m, 1.0);
  ASSERT_EQ(s.measure(0, r), Status::kOk);  // 2.0, 1.0, 1.0
  EXPECT_DOUBLE_EQ(r.range_m, 1.0);
  EXPECT_DOUBLE_EQ(s.last_reading(0).range_m, 1.0);
  // A silent sensor is unavailable once its whole window is silent, as on GPIO.
  s.set_silent(0, true);
  EXPECT_EQ(s.measure(0, r), Status::kOk);
  EXPECT_EQ(s.measure(0, r), Status::kOk);
  EXPECT_EQ(s.measure(0, r), Status::kUnavailable);
  EXPECT_FALSE(s.last_reading(0).valid);
  // activate() starts the windows afresh.
  s.set_silent(0, false);
  ASSERT_EQ(s.deactivate(), Status::kOk);
  ASSERT_EQ(s.activate(), Status::kOk);
  ASSERT_EQ(s.measure(0, r), Status::kOk);
  EXPECT_TRUE(r.valid);
  EXPECT_DOUBLE_EQ(r.range_m, 1.0);
}
