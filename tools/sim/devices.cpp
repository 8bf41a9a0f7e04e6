// SPDX-License-Identifier: Apache-2.0
#include "sim/devices.hpp"
#include "core/geometry.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

namespace followd::sim {

hal::Status WorldCamera::activate() {
  active_ = true;
  first_due_ = time_.clock.now();
  next_slot_ = 0;
  return hal::Status::kOk;
}

hal::Status WorldCamera::deactivate() {
  active_ = false;
  return hal::Status::kOk;
}

std::optional<hal::Frame> WorldCamera::grab(core::Duration /*timeout*/) {
  if (!active_) return std::nullopt;
  // Frame slot k (0-based) is due at first_due_ + k / rate_hz; a late poll
  // takes the newest due slot (a real camera drops the older ones).
  const double elapsed_s = core::to_seconds(time_.clock.now() - first_due_);
  const auto slot = static_cast<std::uint64_t>(std::floor(elapsed_s * rate_hz_ + 1e-9));
  if (elapsed_s < 0.0 || slot < next_slot_) return std::nullopt;
  next_slot_ = slot + 1;
  plant_.advance_to(time_.now_s());
  hal::Frame f;
  const auto t0 = std::chrono::steady_clock::now();
  renderer_.render(plant_.pose(), time_.now_s(), f.image);
  render_wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.stamp = time_.clock.now();
  f.seq = ++seq_;
  captures_[f.seq % kCaptures] = {f.seq, time_.now_s(), plant_.pose()};
  return f;
}

std::optional<WorldCamera::Capture> WorldCamera::capture(std::uint64_t seq) const {
  const Capture& c = captures_[seq % kCaptures];
  if (c.seq != seq || seq == 0) return std::nullopt;
  return c;
}

hal::Status PlantDrive::activate() {
  active_ = true;
  return hal::Status::kOk;
}

hal::Status PlantDrive::deactivate() {
  active_ = false;
  plant_.disable();
  return hal::Status::kOk;
}

hal::Status PlantDrive::command(const core::WheelCommand& cmd) {
  if (!active_) return hal::Status::kNotActive;
  if (!std::isfinite(cmd.left_rad_s) || !std::isfinite(cmd.right_rad_s)) return hal::Status::kInvalid;
  plant_.advance_to(time_.now_s());  // the previous command acted until now
  plant_.command(cmd);
  ++commands_;
  return hal::Status::kOk;
}

hal::Status PlantDrive::feedback(hal::DriveFeedback& out) {
  if (!active_) return hal::Status::kNotActive;
  plant_.advance_to(time_.now_s());
  const core::WheelCommand w = plant_.wheel_speed();
  out.left = {w.left_rad_s, plant_.left_angle_rad(), false, 0};
  out.right = {w.right_rad_s, plant_.right_angle_rad(), false, 0};
  out.stamp = time_.clock.now();
  return hal::Status::kOk;
}

std::optional<double> ultrasonic_truth(const World& world, DiffDrivePlant& plant,
                                       const hal::UltrasonicSensorParams& m, double max_range_m, double t_s) {
  plant.advance_to(t_s);
  const Pose2& p = plant.pose();
  const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
  const Vec2 origin{p.x_m + c * m.forward_m - s * m.left_m, p.y_m + s * m.forward_m + c * m.left_m};
  const double axis = p.yaw_rad + core::deg_to_rad(m.yaw_deg);
  const double half = core::deg_to_rad(0.5 * m.cone_deg);
  constexpr double kSensorHeight_m = 0.35;
  std::optional<double> best;
  for (int i = -3; i <= 3; ++i) {
    const auto r = world.ray_cast(origin, axis + half * i / 3.0, kSensorHeight_m, max_range_m, t_s);
    if (r && (!best || *r < *best)) best = r;
  }
  return best;
}

}  // namespace followd::sim
