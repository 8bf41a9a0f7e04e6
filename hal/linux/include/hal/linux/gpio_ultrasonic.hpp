// SPDX-License-Identifier: Apache-2.0
#pragma once
// HC-SR04 ultrasonic sensors on GPIO lines through libgpiod 1.6 (the v1 API
// of Debian 12). Per ping: wait for ECHO low, a 10 us TRIG pulse, then
// both-edge events on ECHO with kernel timestamps; the pulse width between
// them is the round trip (hal/ultrasonic.hpp turns it into metres, with the
// temperature-compensated speed of sound, and the N pings into a median).
// Sensors share the air: pings of all sensors are serialised with
// inter_ping_gap_ms between them so one sensor's echo is not heard by the next.
#include <cstddef>
#include <string>
#include <vector>

#include "hal/params.hpp"
#include "hal/range_sensor.hpp"
#include "hal/ultrasonic.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace followd::hal::gpio {

class GpioUltrasonic final : public RangeSensor {
 public:
  explicit GpioUltrasonic(const RangeParams& p);
  ~GpioUltrasonic() override;
  GpioUltrasonic(const GpioUltrasonic&) = delete;
  GpioUltrasonic& operator=(const GpioUltrasonic&) = delete;

  /// Opens the chips and requests TRIG as output (low) and ECHO for both
  /// edges. kUnavailable with last_error() naming chip and line on failure.
  Status configure() override;
  Status activate() override;
  /// Drives every TRIG low. Lines stay requested until destruction.
  Status deactivate() override;

  [[nodiscard]] std::size_t sensor_count() const override { return sensors_.size(); }
  /// Blocks for median_samples pings, each at most no_echo_timeout_ms plus
  /// a few ms. kUnavailable: silent sensor (no ECHO pulse in any ping).
  /// kBusError: a GPIO call failed. Stamp: the trigger time of the last ping.
  Status measure(std::size_t index, core::RangeReading& out) override;

  [[nodiscard]] std::string last_error() const { return error_; }

 private:
  struct Sensor {
    UltrasonicSensorParams params;
    gpiod_chip* chip = nullptr;
    gpiod_line* trigger = nullptr;
    gpiod_line* echo = nullptr;
  };
  Ping ping(Sensor& s, core::Timestamp& trigger_time, bool& gpio_error);
  void release();

  RangeParams params_;
  std::vector<Sensor> sensors_;
  std::vector<Ping> pings_;  ///< sized once in configure()
  std::vector<double> scratch_;
  core::Timestamp quiet_until_{};  ///< no trigger before this (echoes die out)
  bool configured_ = false;
  bool active_ = false;
  std::string error_;
};

}  // namespace followd::hal::gpio
