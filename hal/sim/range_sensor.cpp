// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/range_sensor.hpp"

#include <algorithm>

#include "hal/sim/noise_stream.hpp"

namespace followd::hal::sim {

namespace {
constexpr int kMaxPings = 15;  // RangeParams::median_samples upper bound
}

SimRangeSensor::SimRangeSensor(const RangeParams& p, Clock& clock, RangeTruthFn truth)
    : params_(p),
      clock_(clock),
      truth_(std::move(truth)),
      silent_(p.sensors.size(), false),
      windows_(p.sensors.size(),
               PingWindow(static_cast<std::size_t>(std::clamp(p.median_samples, 1, kMaxPings)))),
      last_(p.sensors.size()) {
  // normal_distribution needs a positive deviation; 0 noise is handled in measure().
  const std::normal_distribution<double> range(0.0, std::max(p.sim_noise_std_m, 1e-12));
  for (std::size_t i = 0; i < p.sensors.size(); ++i)
    noise_.push_back({noise_stream(p.sim_seed, NoiseSource::kRange, i), range});
}

Status SimRangeSensor::configure() {
  if (!truth_ || silent_.empty() || params_.median_samples < 1 || params_.median_samples > kMaxPings) {
    return Status::kInvalid;
  }
  configured_ = true;
  return Status::kOk;
}

Status SimRangeSensor::activate() {
  if (!configured_) return Status::kNotActive;
  for (PingWindow& w : windows_) w.clear();  // a reading after a pause starts afresh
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
  Ping ping{PingKind::kSilent, 0.0};
  if (!silent_[index]) {
    const std::optional<double> truth = truth_(index, now);
    Noise& noise = noise_[index];
    const bool lost = noise.loss(noise.rng) < params_.sim_no_echo_probability;
    const double r = truth ? *truth + (params_.sim_noise_std_m > 0.0 ? noise.range(noise.rng) : 0.0) : 0.0;
    ping = !truth || lost || r < params_.min_range_m || r > params_.max_range_m ? Ping{PingKind::kNoEcho, 0.0}
                                                                                : Ping{PingKind::kRange, r};
  }
  windows_[index].push(ping);
  const Status s = windows_[index].combine(out);
  last_[index] = out;
  return s;
}

}  // namespace followd::hal::sim
