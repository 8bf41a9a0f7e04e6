// SPDX-License-Identifier: Apache-2.0
#pragma once
// HC-SR04 ultrasonic sensors on GPIO lines through libgpiod 1.6 (the v1 API
// of Debian 12). Per ping: wait for ECHO low, a 10 us TRIG pulse, then
// both-edge events on ECHO with kernel timestamps; the pulse width between
// them is the round trip (hal/ultrasonic.hpp turns it into metres, with the
// temperature-compensated speed of sound, and a sensor's last pings into a
// median). Sensors share the air: pings of all sensors are serialised, and
// the next one waits inter_ping_gap_ms after the last ping's end and after
// its no-echo time-out (its burst can still echo from far away after a
// near echo ended it), so one sensor's echo is not heard by the next.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "hal/clock.hpp"
#include "hal/params.hpp"
#include "hal/range_sensor.hpp"
#include "hal/ultrasonic.hpp"

namespace followd::hal::gpio {

/// The sensors' TRIG and ECHO lines: libgpiod in the daemon, a scripted
/// HC-SR04 in tests (there is no GPIO chip to drive on the build machine).
class UltrasonicLines {
 public:
  virtual ~UltrasonicLines() = default;
  /// Requests TRIG (output, low) and ECHO (both edges) of every sensor.
  /// false with `error` naming the sensor, chip and lines.
  virtual bool open(const std::vector<UltrasonicSensorParams>& sensors, std::string& error) = 0;
  virtual void close() noexcept = 0;
  /// Drives every TRIG low.
  virtual void idle() noexcept = 0;
  /// Fires one ping of `sensor` and blocks until its ECHO pulse ended or
  /// timed out (p.no_echo_timeout_ms per edge plus a margin); `trigger` is
  /// the trigger time. kBusError: a GPIO call failed.
  virtual Status fire(std::size_t sensor, const RangeParams& p, core::Timestamp& trigger, Ping& ping) = 0;
};

/// libgpiod 1.6.
[[nodiscard]] std::unique_ptr<UltrasonicLines> make_libgpiod_lines();

class GpioUltrasonic final : public RangeSensor {
 public:
  /// On libgpiod and CLOCK_MONOTONIC.
  explicit GpioUltrasonic(const RangeParams& p);
  /// On `lines` and `clock` (the clock paces the pause between pings; it
  /// must outlive this).
  GpioUltrasonic(const RangeParams& p, std::unique_ptr<UltrasonicLines> lines, Clock& clock);
  ~GpioUltrasonic() override;
  GpioUltrasonic(const GpioUltrasonic&) = delete;
  GpioUltrasonic& operator=(const GpioUltrasonic&) = delete;

  /// Opens the chips and requests TRIG as output (low) and ECHO for both
  /// edges. kUnavailable with last_error() naming chip and line on failure.
  Status configure() override;
  Status activate() override;
  /// Drives every TRIG low. Lines stay requested until destruction.
  Status deactivate() override;

  /// The configured sensors, known before configure(): the pipeline decides
  /// at construction whether it runs fl-range (counting the opened lines
  /// here left a GPIO robot without range readings, hence without the
  /// obstacle stop).
  [[nodiscard]] std::size_t sensor_count() const override { return params_.sensors.size(); }
  /// One ping: at most no_echo_timeout_ms plus a few ms, after the pause
  /// the previous ping needs. The reading is the median of the sensor's
  /// last median_samples pings. kUnavailable: silent sensor (no ECHO pulse
  /// in any of them). kBusError: a GPIO call failed. Stamp: this ping's
  /// trigger time.
  Status measure(std::size_t index, core::RangeReading& out) override;

  [[nodiscard]] std::string last_error() const { return error_; }

 private:
  RangeParams params_;
  MonotonicSystemClock system_clock_;
  Clock& clock_;
  std::unique_ptr<UltrasonicLines> lines_;
  std::vector<PingWindow> windows_;  ///< one per sensor, sized in configure()
  core::Timestamp quiet_until_{};    ///< no trigger before this (echoes die out)
  bool configured_ = false;
  bool active_ = false;
  std::string error_;
};

}  // namespace followd::hal::gpio
