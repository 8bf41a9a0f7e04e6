// SPDX-License-Identifier: Apache-2.0
#pragma once
// Start-up check of the servo's set point against the camera: the desired box
// s* (a person of person_height_m standing at follow_distance_m, method.md 3.2)
// must lie inside the image. When it does not, the camera cannot see the whole
// person at the set point: the tracker's box is clipped at the image border
// exactly where the robot is meant to hold, and the depth Z = fy*H/h that the
// servo derives from the box height is biased (the simulator measured a 2 m
// set point with fy 554 at 0.9 m: the feet leave the image below 2.08 m, the
// robot lags at 2.4-2.8 m). Not real-time code: called once at start-up.
#include <string>

#include "core/camera_model.hpp"
#include "servo/controller.hpp"

namespace followd::servo {

/// The desired box s* in pixels (pinhole projection of the controller's
/// normalised desired corners, distortion applied).
[[nodiscard]] core::Box desired_box_px(const Controller& controller, const core::CameraParams& camera);

/// Empty when s* fits in the image; otherwise one sentence naming the keys
/// involved and what would make it fit (the largest fy_px, the shortest
/// follow_distance_m).
[[nodiscard]] std::string framing_problem(const Controller& controller, const core::CameraParams& camera);

}  // namespace followd::servo
