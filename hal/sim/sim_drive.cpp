// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/sim_drive.hpp"

#include <algorithm>
#include <cmath>

namespace followd::hal::sim {

Status SimDrive::configure() {
  configured_ = true;
  last_update_ = clock_.now();
  return Status::kOk;
}

Status SimDrive::activate() {
  if (!configured_) return Status::kNotActive;
  advance(clock_.now());
  active_ = true;
  target_ = {};
  last_command_ = clock_.now();
  return Status::kOk;
}

Status SimDrive::deactivate() {
  advance(clock_.now());
  active_ = false;
  target_ = {};
  return Status::kOk;
}

Status SimDrive::command(const core::WheelCommand& cmd) {
  if (!active_) return Status::kNotActive;
  if (fault_.load(std::memory_order_relaxed)) return Status::kDeviceFault;
  if (!std::isfinite(cmd.left_rad_s) || !std::isfinite(cmd.right_rad_s)) return Status::kInvalid;
  const core::Timestamp now = clock_.now();
  advance(now);
  target_ = {std::clamp(cmd.left_rad_s, -p_.max_wheel_rad_s, p_.max_wheel_rad_s),
             std::clamp(cmd.right_rad_s, -p_.max_wheel_rad_s, p_.max_wheel_rad_s)};
  last_command_ = now;
  ++commands_;
  return Status::kOk;
}

Status SimDrive::feedback(DriveFeedback& out) {
  if (!configured_) return Status::kNotActive;
  advance(clock_.now());
  out = state_;
  return fault_.load(std::memory_order_relaxed) ? Status::kDeviceFault : Status::kOk;
}

Status SimDrive::clear_faults() {
  fault_.store(false, std::memory_order_relaxed);
  return Status::kOk;
}

void SimDrive::advance(core::Timestamp now) noexcept {
  const double dt = core::to_seconds(now - last_update_);
  if (dt <= 0.0) return;
  last_update_ = now;
  const bool fault = fault_.load(std::memory_order_relaxed);
  const bool timed_out = core::to_seconds(now - last_command_) > p_.command_timeout_s;
  const core::WheelCommand goal = (!active_ || fault || timed_out) ? core::WheelCommand{} : target_;
  const double a = 1.0 - std::exp(-dt / p_.tau_s);
  const auto step = [&](WheelState& w, double target) {
    const double before = w.velocity_rad_s;
    w.velocity_rad_s += a * (target - before);
    w.position_rad += 0.5 * (before + w.velocity_rad_s) * dt;
    w.fault = fault;
    w.fault_code = fault ? 1u : 0u;
  };
  step(state_.left, goal.left_rad_s);
  step(state_.right, goal.right_rad_s);
  state_.stamp = now;
}

}  // namespace followd::hal::sim
