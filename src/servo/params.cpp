// SPDX-License-Identifier: Apache-2.0
#include "servo/params.hpp"

namespace followd::servo {

void describe(core::FieldVisitor& f, ServoParams& p) {
  f.real("follow_distance_m", p.follow_distance_m, {0.5, 10.0}, "m", "desired distance to the person");
  f.real("follow_band_m", p.follow_band_m, {0.0, 5.0}, "m", "tolerated distance error");
  f.real("max_linear_m_s", p.max_linear_m_s, {0.0, 5.0}, "m/s", "forward speed limit");
  f.real("max_angular_rad_s", p.max_angular_rad_s, {0.0, 10.0}, "rad/s", "yaw rate limit");
}

}  // namespace followd::servo
