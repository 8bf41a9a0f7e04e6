// SPDX-License-Identifier: Apache-2.0
// fl-range's schedule on the GPIO backend with scripted HC-SR04s (no GPIO
// chip on the build machine): one ping per cycle, the sensors in turn, the
// median over each sensor's last pings, the pause between pings, and the
// freshness the servo needs (servo.range_fresh_s).
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <map>

#include "app/pipeline.hpp"
#include "core/periodic.hpp"
#include "fake_camera.hpp"
#include "fake_guider.hpp"
#include "hal/linux/gpio_ultrasonic.hpp"
#include "hal/sim/sim_drive.hpp"
#include "hal/sim/stepped_clock.hpp"
#include "servo/params.hpp"

namespace followd::app {
namespace {

using std::chrono::milliseconds;

/// HC-SR04s on a stepped clock: a ping takes the ECHO start (0.5 ms) plus
/// the pulse (the round trip, or the 38 ms no-echo pulse) of clock time.
class ScriptedLines final : public hal::gpio::UltrasonicLines {
 public:
  explicit ScriptedLines(hal::sim::SteppedClock& clock) : clock_(clock) {}
  bool open(const std::vector<hal::UltrasonicSensorParams>& sensors, std::string&) override {
    opened = sensors.size();
    return true;
  }
  void close() noexcept override { opened = 0; }
  void idle() noexcept override {}
  hal::Status fire(std::size_t sensor, const hal::RangeParams& p, core::Timestamp& trigger,
                   hal::Ping& ping) override {
    if (sensor >= opened) return hal::Status::kInvalid;
    trigger = clock_.now();
    triggers.push_back({sensor, trigger});
    const std::optional<double> r = range_m ? range_m(sensor, triggers.size()) : std::nullopt;
    const double pulse_s =
        r ? 2.0 * *r / hal::speed_of_sound_m_s(p.temperature_c) : 1e-3 * p.no_echo_timeout_ms;
    clock_.advance(core::from_seconds(0.5e-3 + pulse_s));
    ping = r ? hal::Ping{hal::PingKind::kRange, *r} : hal::Ping{hal::PingKind::kNoEcho, 0.0};
    return hal::Status::kOk;
  }

  struct Trigger {
    std::size_t sensor;
    core::Timestamp t;
  };
  std::vector<Trigger> triggers;
  /// Range seen by `sensor` at the n-th ping overall (nullopt: no echo); unset: nothing echoes.
  std::function<std::optional<double>(std::size_t sensor, std::size_t n)> range_m;
  std::size_t opened = 0;

 private:
  hal::sim::SteppedClock& clock_;
};

struct GpioRig {
  hal::sim::SteppedClock clock;
  ScriptedLines* lines = nullptr;
  std::unique_ptr<hal::gpio::GpioUltrasonic> sensor;
  explicit GpioRig(const hal::RangeParams& p) {
    auto l = std::make_unique<ScriptedLines>(clock);
    lines = l.get();
    sensor = std::make_unique<hal::gpio::GpioUltrasonic>(p, std::move(l), clock);
  }
};

/// Runs fl-range's loop (Pipeline::range_loop: a periodic schedule, one
/// RangeRoundRobin cycle each) for `duration`; calls `on_reading(previous,
/// fresh)` each time a sensor's reading is replaced.
void run_range_loop(
    GpioRig& rig, core::Duration period, core::Duration duration,
    const std::function<void(const core::RangeReading&, const core::RangeReading&)>& on_reading) {
  std::array<core::RangeReading, 4> readings{};
  std::array<bool, 4> seen{};
  hal::RangeRoundRobin rounds;
  core::PeriodicSchedule sched(period, rig.clock.now());
  const core::Timestamp end = rig.clock.now() + duration;
  while (rig.clock.now() < end) {
    rig.clock.sleep_until(sched.deadline());
    (void)sched.wake(rig.clock.now());
    const std::size_t i = rounds.next();
    const core::RangeReading previous = readings[i];
    ASSERT_EQ(rounds.cycle(*rig.sensor, rig.clock, readings), hal::Status::kOk);
    if (seen[i]) on_reading(previous, readings[i]);
    seen[i] = true;
  }
}

TEST(RangeRounds, three_sensors_without_echo_are_each_refreshed_within_range_fresh_s) {
  const hal::RangeParams p;  // the default layout: front, 40 deg left, 40 deg right; median of 3
  ASSERT_EQ(p.sensors.size(), 3u);
  GpioRig rig(p);
  ASSERT_EQ(rig.sensor->configure(), hal::Status::kOk);
  ASSERT_EQ(rig.sensor->activate(), hal::Status::kOk);
  const double period_s = DaemonParams{}.range_period_s();  // fl-range at 20 Hz
  const hal::RangeTiming timing = hal::range_timing(p, period_s);
  // The arithmetic: a 39 ms ping + 10 ms gap fits the 50 ms cycle; three
  // sensors refresh every 150 ms; a reading is 189 ms old when the next
  // one's ping ends, inside the servo's 0.2 s.
  EXPECT_NEAR(timing.slot_s, 0.050, 1e-9);
  EXPECT_NEAR(timing.refresh_s, 0.150, 1e-9);
  EXPECT_NEAR(timing.worst_age_s, 0.189, 1e-9);
  const double fresh_s = servo::ServoParams{}.range_fresh_s;
  ASSERT_LE(timing.worst_age_s, fresh_s);

  double worst_age_s = 0.0;
  double worst_refresh_s = 0.0;
  std::size_t replaced = 0;
  run_range_loop(rig, core::from_seconds(period_s), milliseconds(3000),
                 [&](const core::RangeReading& previous, const core::RangeReading& fresh) {
                   // Until `fresh` is published (now), the servo holds `previous`.
                   worst_age_s = std::max(worst_age_s, core::to_seconds(rig.clock.now() - previous.stamp));
                   worst_refresh_s =
                       std::max(worst_refresh_s, core::to_seconds(fresh.stamp - previous.stamp));
                   EXPECT_FALSE(fresh.valid);  // nothing echoes
                   ++replaced;
                 });
  EXPECT_GT(replaced, 50u);
  EXPECT_LE(worst_refresh_s, timing.refresh_s + 1e-6);
  EXPECT_LE(worst_age_s, timing.worst_age_s + 1e-6);
  EXPECT_LE(worst_age_s, fresh_s);
}

TEST(RangeRounds, median_over_a_sensors_last_pings_rejects_one_outlier) {
  hal::RangeParams p;
  p.sensors.resize(1);
  GpioRig rig(p);
  // 1.0 m, except the fourth ping reads 3.0 m (a stray echo).
  rig.lines->range_m = [](std::size_t, std::size_t n) { return std::optional<double>(n == 4 ? 3.0 : 1.0); };
  ASSERT_EQ(rig.sensor->configure(), hal::Status::kOk);
  ASSERT_EQ(rig.sensor->activate(), hal::Status::kOk);
  for (int k = 0; k < 8; ++k) {
    core::RangeReading r;
    ASSERT_EQ(rig.sensor->measure(0, r), hal::Status::kOk);
    EXPECT_TRUE(r.valid);
    EXPECT_NEAR(r.range_m, 1.0, 1e-9) << "ping " << k + 1;
    EXPECT_EQ(r.stamp, rig.lines->triggers.back().t);  // stamped with this ping's trigger
  }
  EXPECT_EQ(rig.lines->triggers.size(), 8u);  // one ping per measure()
}

TEST(RangeRounds, after_a_near_echo_the_next_ping_waits_for_the_no_echo_time_out_and_the_gap) {
  hal::RangeParams p;  // three sensors, 38 ms no-echo time-out, 10 ms gap
  GpioRig rig(p);
  // Sensor 0 sees a wall 0.3 m away (a 1.75 ms pulse); its burst still
  // echoes from farther away for the whole no-echo time-out.
  rig.lines->range_m = [](std::size_t s, std::size_t) {
    return s == 0 ? std::optional<double>(0.3) : std::nullopt;
  };
  ASSERT_EQ(rig.sensor->configure(), hal::Status::kOk);
  ASSERT_EQ(rig.sensor->activate(), hal::Status::kOk);
  core::RangeReading r;
  for (std::size_t i = 0; i < 6; ++i) ASSERT_EQ(rig.sensor->measure(i % 3, r), hal::Status::kOk);
  const auto& t = rig.lines->triggers;
  ASSERT_EQ(t.size(), 6u);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GE(t[k].t - t[k - 1].t, milliseconds(48)) << "ping " << k;
}

TEST(RangeRounds, pipeline_reads_gpio_sensors_counted_before_configure) {
  // The pipeline decides at construction whether it runs fl-range; a GPIO
  // backend that counted only opened lines was never configured nor read.
  hal::RangeParams p;
  GpioRig rig(p);
  EXPECT_EQ(rig.sensor->sensor_count(), 3u);
  testing::FakeCamera camera{rig.clock, 0, milliseconds(30)};
  hal::sim::SimDrive drive{rig.clock};
  testing::FakeGuider g;
  Pipeline pipeline{g.dp, {camera, drive, rig.sensor.get(), rig.clock}, g.vision, g.stage, milliseconds(10)};
  std::string error;
  ASSERT_TRUE(pipeline.bring_up(error)) << error;
  EXPECT_EQ(rig.lines->opened, 3u);
  for (int i = 0; i < 40; ++i) (void)pipeline.step();
  EXPECT_GE(pipeline.status().range_readings, 6u);
  // Sensors in turn: 0, 1, 2, 0, ...
  ASSERT_GE(rig.lines->triggers.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(rig.lines->triggers[k].sensor, k % 3);
  (void)pipeline.shut_down();
}

}  // namespace
}  // namespace followd::app
