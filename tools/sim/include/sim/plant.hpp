// SPDX-License-Identifier: Apache-2.0
#pragma once
// The simulated robot: a differential-drive base (method.md 3.1, eq. 28)
// whose wheels follow their commands through a first-order motor lag with
// speed and acceleration limits, and whose body motion sees random wheel
// slip (the encoders count wheel turns, not ground travelled).
#include <random>

#include "core/camera_model.hpp"
#include "core/geometry.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

namespace followd::sim {

class DiffDrivePlant {
 public:
  /// Wheel slip drawn from std::mt19937(seed).
  DiffDrivePlant(const RobotSimSpec& spec, const core::RobotParams& geometry, std::uint32_t seed);
  /// Wheel slip drawn from `slip` (a stream of its own: hal::sim::noise_stream).
  DiffDrivePlant(const RobotSimSpec& spec, const core::RobotParams& geometry, std::mt19937 slip);

  /// Wheel speed set-points (rad/s, positive forward); held until the next call.
  void command(const core::WheelCommand& cmd) noexcept { cmd_ = cmd; }
  /// Coasts to a stop: the drives are disabled.
  void disable() noexcept { cmd_ = {}; }
  /// Integrates `dt_s` seconds (internally in 1 ms steps).
  void step(double dt_s);
  /// Integrates up to scenario time `t_s` (no-op if already there). The
  /// devices call this before every grab, range ping, feedback and command,
  /// so the pipeline, which advances the clock itself, always sees the robot
  /// where it is now and each command acts from the moment it was given.
  void advance_to(double t_s) {
    if (t_s > time_s_) step(t_s - time_s_);
  }
  /// Scenario time the plant has been integrated to.
  [[nodiscard]] double time_s() const noexcept { return time_s_; }

  [[nodiscard]] const Pose2& pose() const noexcept { return pose_; }
  /// Actual wheel speeds (rad/s) and encoder angles (rad).
  [[nodiscard]] core::WheelCommand wheel_speed() const noexcept { return {wl_, wr_}; }
  [[nodiscard]] double left_angle_rad() const noexcept { return left_angle_; }
  [[nodiscard]] double right_angle_rad() const noexcept { return right_angle_; }
  /// Body velocity over ground, including slip.
  [[nodiscard]] core::Twist body_twist() const noexcept { return twist_; }

 private:
  RobotSimSpec spec_;
  core::RobotParams geo_;
  core::WheelCommand cmd_{};
  Pose2 pose_;
  double wl_ = 0.0, wr_ = 0.0;
  double left_angle_ = 0.0, right_angle_ = 0.0;
  double slip_l_ = 0.0, slip_r_ = 0.0;
  core::Twist twist_{};
  double time_s_ = 0.0;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
};

}  // namespace followd::sim
