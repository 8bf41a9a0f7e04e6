// SPDX-License-Identifier: Apache-2.0
#pragma once
// Simulated ultrasonic sensors: the true range comes from a callback (the
// simulator's plant, a test's script), the sensor adds what a real HC-SR04
// does to it: Gaussian noise, missing echoes, a maximum range, a median of
// several pings, and can be made silent (fault injection). Like the GPIO
// backend, measure() fires one ping and the reading is the median of the
// sensor's last median_samples pings (hal::PingWindow); it answers at once
// (no echo time) and the stepped simulator reads one sensor per fl-range
// period in turn (app::Pipeline::set_stepped_range_round), as fl-range does.
// (Before session 11 every measure() fired median_samples fresh pings and
// every sensor was read each period: each reading fresh every 50 ms instead
// of every 150 ms, so the simulated obstacle stop saw passers-by sooner and
// for longer than the robot would.)
#include <cstddef>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "hal/clock.hpp"
#include "hal/params.hpp"
#include "hal/range_sensor.hpp"
#include "hal/ultrasonic.hpp"

namespace followd::hal::sim {

/// True distance (m) from sensor `index` to the nearest obstacle in its cone
/// at time `t`, or nullopt when nothing is there. Called on the thread that
/// calls measure(); the callee makes its plant safe to read from there.
using RangeTruthFn = std::function<std::optional<double>(std::size_t index, core::Timestamp t)>;

class SimRangeSensor final : public RangeSensor {
 public:
  /// One simulated sensor per p.sensors entry. Uses median_samples,
  /// min/max_range_m and the sim_* settings. The clock must outlive this.
  /// The ping windows are cleared on activate(), as the GPIO backend's.
  /// Sensor i draws its noise from noise_stream(sim_seed, kRange, i), so a
  /// sensor's noise does not depend on how many others there are or how
  /// often they ping (one generator for all moved one run's % in band by 14
  /// points when two sensors were added).
  SimRangeSensor(const RangeParams& p, Clock& clock, RangeTruthFn truth);

  Status configure() override;
  Status activate() override;
  Status deactivate() override;

  [[nodiscard]] std::size_t sensor_count() const override { return silent_.size(); }
  /// One ping of sensor `index`; the reading is the median of its last
  /// median_samples pings (fewer right after activate()). Real-time safe
  /// (no allocation). Does not advance the clock: a real sensor blocks up to
  /// one echo time-out per ping, a simulated one returns at once. kInvalid
  /// for an index out of range.
  Status measure(std::size_t index, core::RangeReading& out) override;

  /// The last reading measure() gave for sensor `index` (invalid before the
  /// first), for a simulator's trace. Read it on the thread that measures.
  [[nodiscard]] const core::RangeReading& last_reading(std::size_t index) const { return last_.at(index); }

  /// Fault injection: a silent sensor never returns an echo.
  void set_silent(std::size_t index, bool silent);

 private:
  RangeParams params_;
  Clock& clock_;
  RangeTruthFn truth_;
  std::vector<bool> silent_;
  std::vector<PingWindow> windows_;  ///< one per sensor, sized at construction
  std::vector<core::RangeReading> last_;
  struct Noise {
    std::mt19937 rng;
    std::normal_distribution<double> range;  // keeps a spare draw: one per stream
    std::uniform_real_distribution<double> loss{0.0, 1.0};
  };
  std::vector<Noise> noise_;  ///< one per sensor
  bool configured_ = false;
  bool active_ = false;
};

}  // namespace followd::hal::sim
