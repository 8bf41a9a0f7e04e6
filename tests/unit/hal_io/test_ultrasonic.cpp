// SPDX-License-Identifier: Apache-2.0
#include <array>
#include <vector>

#include <gtest/gtest.h>

#include "hal/linux/gpio_ultrasonic.hpp"
#include "hal/ultrasonic.hpp"

using namespace std::chrono_literals;
using followd::core::from_ns;
using followd::core::RangeReading;
using followd::hal::classify_ping;
using followd::hal::combine_pings;
using followd::hal::echo_pulse_to_range_m;
using followd::hal::Ping;
using followd::hal::PingKind;
using followd::hal::RangeParams;
using followd::hal::speed_of_sound_m_s;
using followd::hal::Status;

TEST(Ultrasonic, speed_of_sound_follows_temperature) {
  EXPECT_DOUBLE_EQ(speed_of_sound_m_s(0.0), 331.3);
  EXPECT_NEAR(speed_of_sound_m_s(20.0), 343.42, 1e-9);   // 331.3 + 0.606 * 20
  EXPECT_NEAR(speed_of_sound_m_s(-10.0), 325.24, 1e-9);  // 331.3 - 6.06
}

TEST(Ultrasonic, echo_pulse_converts_to_one_way_distance) {
  // 1 ms at 0 degC: sound travels 0.3313 m there and back -> 0.16565 m.
  EXPECT_NEAR(echo_pulse_to_range_m(1ms, 0.0), 0.16565, 1e-9);
  // 1 m at 20 degC is a 2 m round trip: 2 / 343.42 s = 5823.76 us.
  EXPECT_NEAR(echo_pulse_to_range_m(5824us, 20.0), 1.0, 1e-3);
  // Same pulse is a longer distance in warmer air.
  EXPECT_GT(echo_pulse_to_range_m(5824us, 35.0), echo_pulse_to_range_m(5824us, 20.0));
}

TEST(Ultrasonic, pulse_as_long_as_the_no_echo_timeout_is_no_echo_not_a_distance) {
  RangeParams p;  // 38 ms time-out, 0.02 .. 4 m
  const auto rise = from_ns(1'000'000);
  EXPECT_EQ(classify_ping(rise, rise + 38ms, p).kind, PingKind::kNoEcho);
  EXPECT_EQ(classify_ping(rise, rise + 40ms, p).kind, PingKind::kNoEcho);
  // 30 ms would be 5.15 m at 20 degC: beyond max_range_m = 4 m.
  EXPECT_EQ(classify_ping(rise, rise + 30ms, p).kind, PingKind::kNoEcho);
  // 50 us is 8.6 mm: below min_range_m = 2 cm.
  EXPECT_EQ(classify_ping(rise, rise + 50us, p).kind, PingKind::kNoEcho);
  const Ping ok = classify_ping(rise, rise + 5824us, p);
  EXPECT_EQ(ok.kind, PingKind::kRange);
  EXPECT_NEAR(ok.range_m, 1.0, 1e-3);
}

TEST(Ultrasonic, missing_edges_mean_a_silent_sensor) {
  RangeParams p;
  const auto t = from_ns(5'000'000);
  EXPECT_EQ(classify_ping(std::nullopt, std::nullopt, p).kind, PingKind::kSilent);
  EXPECT_EQ(classify_ping(t, std::nullopt, p).kind, PingKind::kSilent);  // stuck high
  EXPECT_EQ(classify_ping(t, t - 1ms, p).kind, PingKind::kSilent);       // edges out of order
}

TEST(Ultrasonic, median_rejects_an_outlier) {
  const std::array<Ping, 5> pings{{{PingKind::kRange, 1.00},
                                   {PingKind::kRange, 3.50},  // multipath outlier
                                   {PingKind::kRange, 1.02},
                                   {PingKind::kRange, 0.99},
                                   {PingKind::kRange, 1.01}}};
  std::vector<double> scratch(5);
  RangeReading r;
  EXPECT_EQ(combine_pings(pings, scratch, r), Status::kOk);
  ASSERT_TRUE(r.valid);
  EXPECT_DOUBLE_EQ(r.range_m, 1.01);  // sorted 0.99 1.00 1.01 1.02 3.50
}

TEST(Ultrasonic, majority_without_echo_is_an_invalid_reading) {
  // 1 range out of 3 pings is not a majority: report "nothing in range".
  const std::array<Ping, 3> pings{
      {{PingKind::kRange, 0.5}, {PingKind::kNoEcho, 0.0}, {PingKind::kNoEcho, 0.0}}};
  std::vector<double> scratch(3);
  RangeReading r;
  r.valid = true;
  EXPECT_EQ(combine_pings(pings, scratch, r), Status::kOk);
  EXPECT_FALSE(r.valid);
}

TEST(Ultrasonic, all_pings_silent_reports_the_sensor_unavailable) {
  const std::array<Ping, 3> pings{};  // default Ping is kSilent
  std::vector<double> scratch(3);
  RangeReading r;
  EXPECT_EQ(combine_pings(pings, scratch, r), Status::kUnavailable);
  EXPECT_FALSE(r.valid);
}

TEST(Ultrasonic, even_count_takes_lower_middle) {
  const std::array<Ping, 4> pings{
      {{PingKind::kRange, 2.0}, {PingKind::kRange, 1.0}, {PingKind::kRange, 4.0}, {PingKind::kRange, 3.0}}};
  std::vector<double> scratch(4);
  RangeReading r;
  EXPECT_EQ(combine_pings(pings, scratch, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.range_m, 2.0);  // sorted 1 2 3 4, lower middle = 2
}

TEST(Ultrasonic, echo_edges_ignore_stray_edges_around_the_pulse) {
  RangeParams p;
  using followd::hal::EchoEdges;
  const auto trigger = from_ns(10'000'000);
  EchoEdges e(trigger);
  e.on_edge(true, trigger - 1ms);     // before the trigger: an old ping's edge
  e.on_edge(false, trigger + 100us);  // falling before any rise: the tail of an old pulse
  EXPECT_FALSE(e.rose());
  e.on_edge(true, trigger + 500us);
  EXPECT_FALSE(e.complete());
  e.on_edge(false, trigger + 500us + 5824us);  // 1 m at 20 degC
  e.on_edge(true, trigger + 20ms);             // after completion: ignored
  ASSERT_TRUE(e.complete());
  const Ping ping = e.classify(p);
  EXPECT_EQ(ping.kind, PingKind::kRange);
  EXPECT_NEAR(ping.range_m, 1.0, 1e-3);
}

TEST(Ultrasonic, echo_edges_without_a_fall_are_a_silent_ping) {
  RangeParams p;
  using followd::hal::EchoEdges;
  const auto trigger = from_ns(10'000'000);
  EchoEdges none(trigger);
  EXPECT_EQ(none.classify(p).kind, PingKind::kSilent);  // no edge at all
  EchoEdges stuck(trigger);
  stuck.on_edge(true, trigger + 500us);
  EXPECT_EQ(stuck.classify(p).kind, PingKind::kSilent);  // ECHO never came down
}

TEST(GpioUltrasonic, missing_chip_fails_configure_naming_sensor_and_chip) {
  RangeParams p;
  p.sensors = {{"rear", "followd-no-such-chip", 5, 6}};
  followd::hal::gpio::GpioUltrasonic s(p);
  EXPECT_EQ(s.configure(), Status::kUnavailable);
  EXPECT_NE(s.last_error().find("range sensor 'rear' (followd-no-such-chip lines 5/6)"), std::string::npos)
      << s.last_error();
  RangeReading r;
  EXPECT_EQ(s.activate(), Status::kNotActive);
  EXPECT_EQ(s.measure(0, r), Status::kNotActive);
}
