// SPDX-License-Identifier: Apache-2.0
#include "servo/trail.hpp"

#include <cmath>

namespace followd::servo {

void Trail::record(const core::PlanarPose& pose, double forward_m, double left_m) noexcept {
  if (!std::isfinite(forward_m) || !std::isfinite(left_m)) return;
  const TrailPoint p = pose.to_odometry(forward_m, left_m);
  // The newest point moves with her until she is `spacing_m` past the one
  // before it: then it stays and a new newest starts.
  if (count_ >= 2) {
    const TrailPoint before = at(count_ - 2);
    if (std::hypot(p.x_m - before.x_m, p.y_m - before.y_m) < spacing_m_) {
      points_[(first_ + count_ - 1) % kCapacity] = p;
      return;
    }
  }
  if (count_ == kCapacity) {
    points_[first_] = p;
    first_ = (first_ + 1) % kCapacity;
  } else {
    points_[(first_ + count_) % kCapacity] = p;
    ++count_;
  }
}

TrailPoint Trail::at(std::size_t i) const noexcept { return points_[(first_ + i) % kCapacity]; }

std::size_t Trail::nearest(const core::PlanarPose& pose) const noexcept {
  std::size_t best = 0;
  double best_d = INFINITY;
  for (std::size_t i = 0; i < count_; ++i) {
    const double d = pose.distance_to(at(i));
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

std::optional<double> Trail::end_heading(double span_m) const noexcept {
  if (count_ < 2) return std::nullopt;
  const TrailPoint e = end();
  for (std::size_t i = count_ - 1; i-- > 0;) {
    const TrailPoint p = at(i);
    if (std::hypot(e.x_m - p.x_m, e.y_m - p.y_m) >= span_m) return std::atan2(e.y_m - p.y_m, e.x_m - p.x_m);
  }
  return std::nullopt;
}

double Trail::length_from(std::size_t i) const noexcept {
  double len = 0.0;
  for (std::size_t k = i; k + 1 < count_; ++k) {
    const TrailPoint a = at(k);
    const TrailPoint b = at(k + 1);
    len += std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
  }
  return len;
}

}  // namespace followd::servo
