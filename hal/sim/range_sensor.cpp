// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/range_sensor.hpp"

#include <algorithm>
#include <array>

#include "hal/sim/noise_stream.hpp"
#include "hal/ultrasonic.hpp"

namespace followd::hal::sim {

namespace {
constexpr std::size_t kMaxPings = 15;  // RangeParams::median_samples upper bound
}

SimRangeSensor::SimRangeSensor(const RangeParams& p, Clock& clock, RangeTruthFn truth, RangeNoise streams)
    : params_(p),
      clock_(clock),
      truth_(std::move(truth)),
      silent_(p.sensors.size(), false),
      pings_(kMaxPings, 0.0) {
  // normal_distribution needs a positive deviation; 0 noise is handled in measure().
  const std::normal_distribution<double> range(0.0, std::max(p.sim_noise_std_m, 1e-12));
  if (streams == RangeNoise::kShared) {
    noise_.push_back({std::mt19937(static_cast<std::mt19937::result_type>(p.sim_seed)), range});
    return;
  }
  for (std::size_t i = 0; i < p.sensors.size(); ++i)
    noise_.push_back({noise_stream(p.sim_seed, NoiseSource::kRange, i), range});
}

Status SimRangeSensor::configure() {
  if (!truth_ || silent_.empty() || params_.median_samples < 1 ||
      static_cast<std::size_t>(params_.median_samples) > kMaxPings) {
    return Status::kInvalid;
  }
  configured_ = true;
  return Status::kOk;
}

Status SimRangeSensor::activate() {
  if (!configured_) return Status::kNotActive;
  active_ = true;
  return Status::kOk;
}

Status SimRangeSensor::deactivate() {
  active_ = false;
  return Status::kOk;
}

void SimRangeSensor::set_silent(std::size_t index, bool silent) {
  if (index < silent_.size()) silent_[index] = silent;
}

Status SimRangeSensor::measure(std::size_t index, core::RangeReading& out) {
  if (!active_) return Status::kNotActive;
  if (index >= silent_.size()) return Status::kInvalid;
  const core::Timestamp now = clock_.now();
  out.sensor = static_cast<std::uint8_t>(index);
  out.stamp = now;
  std::array<Ping, kMaxPings> pings{};
  const auto n = static_cast<std::size_t>(params_.median_samples);
  const std::optional<double> truth = silent_[index] ? std::nullopt : truth_(index, now);
  Noise& noise = noise_[noise_.size() == 1 ? 0 : index];
  for (std::size_t i = 0; i < n; ++i) {
    if (silent_[index]) {
      pings[i] = {PingKind::kSilent, 0.0};
      continue;
    }
    const bool lost = noise.loss(noise.rng) < params_.sim_no_echo_probability;
    const double r = truth ? *truth + (params_.sim_noise_std_m > 0.0 ? noise.range(noise.rng) : 0.0) : 0.0;
    if (!truth || lost || r < params_.min_range_m || r > params_.max_range_m) {
      pings[i] = {PingKind::kNoEcho, 0.0};
    } else {
      pings[i] = {PingKind::kRange, r};
    }
  }
  return combine_pings(std::span<const Ping>(pings.data(), n), pings_, out);
}

}  // namespace followd::hal::sim
