// SPDX-License-Identifier: Apache-2.0
#pragma once
// The camera's calibration and mounting, shared by the servo (IBVS), the
// simulator's renderer and the HAL. Defaults fit a 640x480 webcam with a
// ~60 degree horizontal field of view.
#include "core/fields.hpp"

namespace followd::core {

struct CameraParams {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 554.0;  ///< focal length in pixels (x); 554 px = 60 deg HFOV at 640 px
  double fy_px = 554.0;
  double cx_px = 319.5;  ///< principal point
  double cy_px = 239.5;
  // Brown-Conrady distortion (OpenCV order k1, k2, p1, p2, k3).
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
  double mount_forward_m = 0.0;  ///< method.md 3.2 offset `a`: optical centre ahead of the wheel axis
  double mount_height_m = 0.9;   ///< optical centre above the ground
  double rate_hz = 30.0;         ///< nominal frame rate
};

struct RobotParams {
  double track_width_m = 0.40;    ///< eq. 28 `b`: distance between the wheel contact points
  double wheel_radius_m = 0.085;  ///< eq. 28 `r`
};

void describe(FieldVisitor& f, CameraParams& p);
void describe(FieldVisitor& f, RobotParams& p);

}  // namespace followd::core
