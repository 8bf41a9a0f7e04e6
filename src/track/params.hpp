// SPDX-License-Identifier: Apache-2.0
#pragma once
// Tracker parameters (method.md section 1). Defaults live here only.
#include "core/fields.hpp"

namespace followd::track {

struct TrackerParams {
  double padding = 2.5;              ///< sample window side / target side (method.md 1.1)
  double learning_rate = 0.02;       ///< model interpolation factor (method.md 1.1)
  bool use_tcb_mask = true;          ///< multiply the window by the TCB screening mask m_p (1.3)
  bool use_scale = true;             ///< quadratic-fit scale estimate (1.4)
};

void describe(core::FieldVisitor& f, TrackerParams& p);

}  // namespace followd::track
