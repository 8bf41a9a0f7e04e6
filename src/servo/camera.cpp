// SPDX-License-Identifier: Apache-2.0
#include "servo/camera.hpp"

namespace followd::servo {

bool CameraModel::has_distortion() const noexcept {
  return p_.k1 != 0.0 || p_.k2 != 0.0 || p_.p1 != 0.0 || p_.p2 != 0.0 || p_.k3 != 0.0;
}

Normalized CameraModel::distort(Normalized n) const noexcept {
  const double r2 = n.x * n.x + n.y * n.y;
  const double radial = 1.0 + r2 * (p_.k1 + r2 * (p_.k2 + r2 * p_.k3));
  return {n.x * radial + 2.0 * p_.p1 * n.x * n.y + p_.p2 * (r2 + 2.0 * n.x * n.x),
          n.y * radial + p_.p1 * (r2 + 2.0 * n.y * n.y) + 2.0 * p_.p2 * n.x * n.y};
}

core::Point2 CameraModel::to_pixel(Normalized n) const noexcept {
  const Normalized d = distort(n);
  return {p_.fx_px * d.x + p_.cx_px, p_.fy_px * d.y + p_.cy_px};
}

EdgeTangents CameraModel::edge_tangents() const noexcept {
  return {-normalize({0.0, p_.cy_px}).x, normalize({static_cast<double>(p_.width_px), p_.cy_px}).x};
}

Normalized CameraModel::normalize(core::Point2 px) const noexcept {
  const Normalized d{(px.x_px - p_.cx_px) / p_.fx_px, (px.y_px - p_.cy_px) / p_.fy_px};
  if (!has_distortion()) return d;
  // Fixed point n = (d - tangential(n)) / radial(n); converges for the
  // moderate distortion of webcams in ~10 iterations, 20 leave margin.
  Normalized n = d;
  for (int i = 0; i < 20; ++i) {
    const double r2 = n.x * n.x + n.y * n.y;
    const double radial = 1.0 + r2 * (p_.k1 + r2 * (p_.k2 + r2 * p_.k3));
    const double tx = 2.0 * p_.p1 * n.x * n.y + p_.p2 * (r2 + 2.0 * n.x * n.x);
    const double ty = p_.p1 * (r2 + 2.0 * n.y * n.y) + 2.0 * p_.p2 * n.x * n.y;
    n = {(d.x - tx) / radial, (d.y - ty) / radial};
  }
  return n;
}

}  // namespace followd::servo
