// SPDX-License-Identifier: Apache-2.0
#include "core/camera_model.hpp"

namespace followd::core {

void describe(FieldVisitor& f, CameraParams& p) {
  f.integer("width_px", p.width_px, {16, 7680}, "px", "image width the intrinsics refer to");
  f.integer("height_px", p.height_px, {16, 4320}, "px", "image height the intrinsics refer to");
  f.real("fx_px", p.fx_px, {1.0, 1e5}, "px", "focal length along x");
  f.real("fy_px", p.fy_px, {1.0, 1e5}, "px", "focal length along y");
  f.real("cx_px", p.cx_px, {0.0, 7680.0}, "px", "principal point x");
  f.real("cy_px", p.cy_px, {0.0, 4320.0}, "px", "principal point y");
  f.real("k1", p.k1, {-10.0, 10.0}, "1", "radial distortion k1 (OpenCV model)");
  f.real("k2", p.k2, {-10.0, 10.0}, "1", "radial distortion k2");
  f.real("p1", p.p1, {-1.0, 1.0}, "1", "tangential distortion p1");
  f.real("p2", p.p2, {-1.0, 1.0}, "1", "tangential distortion p2");
  f.real("k3", p.k3, {-10.0, 10.0}, "1", "radial distortion k3");
  f.real("mount_forward_m", p.mount_forward_m, {-1.0, 2.0}, "m",
         "optical centre ahead of the wheel axis (method.md 3.2 offset a)");
  f.real("mount_height_m", p.mount_height_m, {0.05, 3.0}, "m", "optical centre above the ground");
  f.real("rate_hz", p.rate_hz, {1.0, 240.0}, "Hz", "nominal frame rate");
  f.check(p.cx_px < p.width_px, "cx_px", "principal point must lie inside the image width");
  f.check(p.cy_px < p.height_px, "cy_px", "principal point must lie inside the image height");
}

void describe(FieldVisitor& f, RobotParams& p) {
  f.real("track_width_m", p.track_width_m, {0.05, 5.0}, "m",
         "distance between the wheel contact points (eq. 28 b)");
  f.real("wheel_radius_m", p.wheel_radius_m, {0.01, 1.0}, "m", "drive wheel radius (eq. 28 r)");
}

}  // namespace followd::core
