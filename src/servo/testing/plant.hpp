// SPDX-License-Identifier: Apache-2.0
#pragma once
// Kinematic plant for closed-loop tests of the servo (and reusable by the
// simulator): a unicycle robot (eq. 28), its camera (pinhole + distortion,
// mounted `a` ahead of the wheel axis at a height), and a person modelled as
// an upright 3-D rectangle (width x height) standing on the ground and facing
// the camera. Header-only, no allocation.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "core/camera_model.hpp"
#include "core/geometry.hpp"
#include "servo/camera.hpp"
#include "servo/diff_drive.hpp"
#include "servo/params.hpp"

namespace followd::servo::plant {

struct Person {
  double x_m = 0.0;  ///< ground position in the world frame
  double y_m = 0.0;
  double width_m = 0.5;
  double height_m = 1.7;
};

/// Optical centre of the camera in the world frame.
inline Eigen::Vector3d camera_position(const Pose2& robot, const core::CameraParams& cam) {
  return {robot.x_m + cam.mount_forward_m * std::cos(robot.yaw_rad),
          robot.y_m + cam.mount_forward_m * std::sin(robot.yaw_rad), cam.mount_height_m};
}

/// World point -> camera frame (x right, y down, z along the optical axis,
/// which points along the robot's heading).
inline Eigen::Vector3d to_camera(const Pose2& robot, const core::CameraParams& cam,
                                 const Eigen::Vector3d& world) {
  const Eigen::Vector3d rel = world - camera_position(robot, cam);
  const double c = std::cos(robot.yaw_rad);
  const double s = std::sin(robot.yaw_rad);
  const double forward = c * rel.x() + s * rel.y();
  const double left = -s * rel.x() + c * rel.y();
  return {-left, -rel.z(), forward};
}

/// The person's four corners (top-left, top-right, bottom-right, bottom-left as
/// the camera sees them) in the world frame: a rectangle facing the camera.
inline std::array<Eigen::Vector3d, 4> person_corners(const Pose2& robot, const core::CameraParams& cam,
                                                     const Person& p) {
  const Eigen::Vector3d c = camera_position(robot, cam);
  Eigen::Vector2d d(p.x_m - c.x(), p.y_m - c.y());
  d.normalize();
  const Eigen::Vector3d left(-d.y() * 0.5 * p.width_m, d.x() * 0.5 * p.width_m, 0.0);
  const Eigen::Vector3d foot(p.x_m, p.y_m, 0.0);
  const Eigen::Vector3d up(0.0, 0.0, p.height_m);
  return {foot + left + up, foot - left + up, foot - left, foot + left};
}

/// Horizontal distance from the optical centre to the person.
inline double camera_distance_m(const Pose2& robot, const core::CameraParams& cam, const Person& p) {
  const Eigen::Vector3d c = camera_position(robot, cam);
  return std::hypot(p.x_m - c.x(), p.y_m - c.y());
}

/// Bearing of the person from the optical axis, positive to the right (image x).
inline double bearing_rad(const Pose2& robot, const core::CameraParams& cam, const Person& p) {
  const Eigen::Vector3d q = to_camera(robot, cam, {p.x_m, p.y_m, cam.mount_height_m});
  return std::atan2(q.x(), q.z());
}

/// The box a perfect tracker would report: the bounding box of the projected
/// corners, clipped to the image. Empty when the person is behind the camera
/// or entirely outside the image.
inline std::optional<core::Box> observe_box(const Pose2& robot, const core::CameraParams& cam,
                                            const Person& p) {
  const CameraModel model(cam);
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const Eigen::Vector3d& w : person_corners(robot, cam, p)) {
    const Eigen::Vector3d q = to_camera(robot, cam, w);
    if (q.z() < 0.05) return std::nullopt;
    const core::Point2 px = model.to_pixel({q.x() / q.z(), q.y() / q.z()});
    x0 = std::min(x0, px.x_px);
    y0 = std::min(y0, px.y_px);
    x1 = std::max(x1, px.x_px);
    y1 = std::max(y1, px.y_px);
  }
  const core::Box box =
      core::intersection({x0, y0, x1 - x0, y1 - y0},
                         {0.0, 0.0, static_cast<double>(cam.width_px), static_cast<double>(cam.height_px)});
  if (box.w_px < 1.0 || box.h_px < 1.0) return std::nullopt;
  return box;
}

/// A round obstacle standing on the ground (a pillar), world frame.
struct Pillar {
  double x_m = 0.0;
  double y_m = 0.0;
  double radius_m = 0.15;
};

/// What an ultrasonic sensor mounted as `m` reads off `pillars`: the nearest
/// hit of rays fanned across its beam (as the simulator's sensors), none
/// within `max_m`.
inline std::optional<double> sonar_range(const Pose2& robot, const RangeMount& m,
                                         std::span<const Pillar> pillars, double max_m) {
  const double c = std::cos(robot.yaw_rad);
  const double s = std::sin(robot.yaw_rad);
  const Eigen::Vector2d origin(robot.x_m + c * m.forward_m - s * m.left_m,
                               robot.y_m + s * m.forward_m + c * m.left_m);
  std::optional<double> best;
  constexpr int kRays = 7;
  for (int i = 0; i < kRays; ++i) {
    const double a = robot.yaw_rad + m.yaw_rad + m.half_cone_rad * (2.0 * i / (kRays - 1) - 1.0);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    for (const Pillar& p : pillars) {
      const Eigen::Vector2d to = Eigen::Vector2d(p.x_m, p.y_m) - origin;
      const double along = to.dot(d);
      const double miss2 = to.squaredNorm() - along * along;
      const double r2 = p.radius_m * p.radius_m;
      if (miss2 > r2) continue;
      const double t = along - std::sqrt(r2 - miss2);
      if (t >= 0.0 && t <= max_m && (!best || t < *best)) best = t;
    }
  }
  return best;
}

/// Clearance from the robot's centre to the nearest pillar's surface.
inline double pillar_clearance_m(const Pose2& robot, std::span<const Pillar> pillars) {
  double best = INFINITY;
  for (const Pillar& p : pillars)
    best = std::min(best, std::hypot(p.x_m - robot.x_m, p.y_m - robot.y_m) - p.radius_m);
  return best;
}

}  // namespace followd::servo::plant
