// SPDX-License-Identifier: Apache-2.0
#pragma once
// The camera's calibration and mounting, shared by the servo (IBVS), the
// simulator's renderer and the HAL. Defaults fit a 640x480 wide webcam
// (~71 degree horizontal field of view, like a Logitech C920's 78 degree
// diagonal) mounted level at 0.9 m: wide enough that the servo's set point
// (a 1.7 m person at 2 m) fits in the image with its feet 38 px above the
// bottom edge (servo::framing_problem checks it at start-up; a 60 degree
// lens, fy 554, cuts the feet off below 2.08 m).
#include "core/fields.hpp"

namespace followd::core {

struct CameraParams {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 450.0;  ///< focal length in pixels (x); 450 px = 2*atan(320/450) = 70.8 deg HFOV at 640 px
  double fy_px = 450.0;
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
