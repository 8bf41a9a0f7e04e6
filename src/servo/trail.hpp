// SPDX-License-Identifier: Apache-2.0
#pragma once
// The target's trail: where the person walked, in the robot's odometry frame
// (dead-reckoned from the drive's feedback, else the command), from the
// servo's bearing and depth while following (closing15 found 2).
//
// Why: following her bearing, the robot cuts a corner she walks round (the
// kiosk: it ends 0.6 m off the kiosk's east face while she walks round its
// north side), the corner hides her, and a search that only turns in place
// never sees her again. After a loss the search drives along her trail to
// where she was last seen and searches from there (Controller::trail_drive).
//
// A bounded ring: no allocation, fixed-size storage, the oldest points are
// overwritten. Points are kept at least `spacing_m` apart but for the
// newest, which always holds the latest position (the trail's end).
#include <array>
#include <cstddef>
#include <optional>

#include "core/planar_pose.hpp"

namespace followd::servo {

/// Odometry frame (the robot's start pose: x ahead, y left).
using TrailPoint = core::PlanarPoint;

class Trail {
 public:
  static constexpr std::size_t kCapacity = 64;  // 16 m of trail at the default 0.25 m spacing

  explicit Trail(double spacing_m = 0.25) noexcept : spacing_m_(spacing_m) {}

  /// The target seen now at `forward_m` ahead of the wheel axis and `left_m`
  /// to its left of the robot at `pose` (the odometry the points are in:
  /// the Controller's, the clear space's, dead-reckoned once per step).
  void record(const core::PlanarPose& pose, double forward_m, double left_m) noexcept;
  /// Forgets every point.
  void clear() noexcept { count_ = 0; }

  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] bool empty() const noexcept { return count_ == 0; }
  /// Point i in walking order (0: the oldest kept); i < size().
  [[nodiscard]] TrailPoint at(std::size_t i) const noexcept;
  /// Where the target was last seen; only when not empty().
  [[nodiscard]] TrailPoint end() const noexcept { return at(count_ - 1); }
  /// The index of the point nearest the robot at `pose`; only when not empty().
  [[nodiscard]] std::size_t nearest(const core::PlanarPose& pose) const noexcept;
  /// The direction (odometry yaw, rad) she walked at the end: from the
  /// newest point at least `span_m` before the end to the end. None when the
  /// trail is shorter than that.
  [[nodiscard]] std::optional<double> end_heading(double span_m) const noexcept;
  /// The length of the trail from point i to the end.
  [[nodiscard]] double length_from(std::size_t i) const noexcept;

 private:
  double spacing_m_;
  std::array<TrailPoint, kCapacity> points_{};
  std::size_t first_ = 0;  ///< ring index of the oldest point
  std::size_t count_ = 0;
};

}  // namespace followd::servo
