// SPDX-License-Identifier: Apache-2.0
#pragma once
// Visual-servo parameters (method.md section 3). Defaults live here only.
#include "core/fields.hpp"

namespace followd::servo {

struct ServoParams {
  double follow_distance_m = 2.0;   ///< desired distance to the person (paper: 2 m)
  double follow_band_m = 0.5;       ///< tolerated distance error (paper: +-0.5 m)
  double max_linear_m_s = 1.0;      ///< |v| limit
  double max_angular_rad_s = 1.5;   ///< |w| limit
};

void describe(core::FieldVisitor& f, ServoParams& p);

}  // namespace followd::servo
