// SPDX-License-Identifier: Apache-2.0
#pragma once
// Simulated ultrasonic sensors: the true range comes from a callback (the
// simulator's plant, a test's script), the sensor adds what a real HC-SR04
// does to it: Gaussian noise, missing echoes, a maximum range, a median of
// several pings, and can be made silent (fault injection). Unlike the GPIO
// backend (one ping per measure(), the median over the sensor's last pings)
// it answers at once with median_samples fresh pings, and the stepped
// simulator reads every sensor each fl-range period
// (app::Pipeline::set_stepped_range_round).
#include <cstddef>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "hal/clock.hpp"
#include "hal/params.hpp"
#include "hal/range_sensor.hpp"

namespace followd::hal::sim {

/// True distance (m) from sensor `index` to the nearest obstacle in its cone
/// at time `t`, or nullopt when nothing is there. Called on the thread that
/// calls measure(); the callee makes its plant safe to read from there.
using RangeTruthFn = std::function<std::optional<double>(std::size_t index, core::Timestamp t)>;

/// kPerSensor: sensor i draws from noise_stream(sim_seed, kRange, i), so a
/// sensor's noise does not depend on how many others there are or how often
/// they ping. kShared: one generator seeded sim_seed for all (the simulator
/// before session 10; adding two sensors moved one run's % in band by 14
/// points by re-ordering the others' noise).
enum class RangeNoise : std::uint8_t { kPerSensor, kShared };

class SimRangeSensor final : public RangeSensor {
 public:
  /// One simulated sensor per p.sensors entry. Uses median_samples,
  /// min/max_range_m and the sim_* settings. The clock must outlive this.
  SimRangeSensor(const RangeParams& p, Clock& clock, RangeTruthFn truth,
                 RangeNoise streams = RangeNoise::kPerSensor);

  Status configure() override;
  Status activate() override;
  Status deactivate() override;

  [[nodiscard]] std::size_t sensor_count() const override { return silent_.size(); }
  /// Real-time safe (no allocation). Does not advance the clock: a real
  /// sensor blocks up to one echo time-out per ping, a simulated one returns
  /// at once. kInvalid for an index out of range.
  Status measure(std::size_t index, core::RangeReading& out) override;

  /// Fault injection: a silent sensor never returns an echo.
  void set_silent(std::size_t index, bool silent);

 private:
  RangeParams params_;
  Clock& clock_;
  RangeTruthFn truth_;
  std::vector<bool> silent_;
  std::vector<double> pings_;  ///< scratch for the median, sized once
  struct Noise {
    std::mt19937 rng;
    std::normal_distribution<double> range;  // keeps a spare draw: one per stream
    std::uniform_real_distribution<double> loss{0.0, 1.0};
  };
  std::vector<Noise> noise_;  ///< one per sensor, or one for all (RangeNoise)
  bool configured_ = false;
  bool active_ = false;
};

}  // namespace followd::hal::sim
