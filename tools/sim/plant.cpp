// SPDX-License-Identifier: Apache-2.0
#include "sim/plant.hpp"
#include "core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace followd::sim {

DiffDrivePlant::DiffDrivePlant(const RobotSimSpec& spec, const core::RobotParams& geometry,
                               std::uint32_t seed)
    : DiffDrivePlant(spec, geometry, std::mt19937(seed)) {}

DiffDrivePlant::DiffDrivePlant(const RobotSimSpec& spec, const core::RobotParams& geometry, std::mt19937 slip)
    : spec_(spec),
      geo_(geometry),
      pose_{spec.x_m, spec.y_m, core::deg_to_rad(spec.yaw_deg)},
      rng_(std::move(slip)) {}

void DiffDrivePlant::step(double dt_s) {
  constexpr double kStep_s = 0.001;
  const int n = std::max(1, static_cast<int>(std::lround(dt_s / kStep_s)));
  const double h = dt_s / n;
  // Slip is a slowly varying relative error per wheel (1 s correlation time).
  const double slip_decay = std::exp(-h / 1.0);
  const double slip_kick = spec_.slip_noise * std::sqrt(1.0 - slip_decay * slip_decay);
  auto motor = [&](double w, double target) {
    const double limited = std::clamp(target, -spec_.max_wheel_rad_s, spec_.max_wheel_rad_s);
    const double want = spec_.motor_lag_s > 0.0 ? (limited - w) / spec_.motor_lag_s : (limited - w) / h;
    const double accel = std::clamp(want, -spec_.max_wheel_accel_rad_s2, spec_.max_wheel_accel_rad_s2);
    return w + accel * h;
  };
  for (int i = 0; i < n; ++i) {
    wl_ = motor(wl_, cmd_.left_rad_s);
    wr_ = motor(wr_, cmd_.right_rad_s);
    left_angle_ += wl_ * h;
    right_angle_ += wr_ * h;
    slip_l_ = slip_decay * slip_l_ + slip_kick * unit_(rng_);
    slip_r_ = slip_decay * slip_r_ + slip_kick * unit_(rng_);
    // eq. 28 inverted: v = r (wR + wL) / 2, w = r (wR - wL) / b, with slip on the ground speeds.
    const double vl = geo_.wheel_radius_m * wl_ * (1.0 + slip_l_);
    const double vr = geo_.wheel_radius_m * wr_ * (1.0 + slip_r_);
    twist_ = {0.5 * (vl + vr), (vr - vl) / geo_.track_width_m};
    const double mid_yaw = pose_.yaw_rad + 0.5 * twist_.angular_rad_s * h;
    pose_.x_m += twist_.linear_m_s * std::cos(mid_yaw) * h;
    pose_.y_m += twist_.linear_m_s * std::sin(mid_yaw) * h;
    pose_.yaw_rad += twist_.angular_rad_s * h;
  }
  pose_.yaw_rad = std::remainder(pose_.yaw_rad, 2.0 * std::numbers::pi);
  time_s_ += dt_s;
}

}  // namespace followd::sim
