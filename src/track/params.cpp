// SPDX-License-Identifier: Apache-2.0
#include "track/params.hpp"

namespace followd::track {

void describe(core::FieldVisitor& f, TrackerParams& p) {
  f.real("padding", p.padding, {1.0, 5.0}, "1", "sample window side over target side (1.1)");
  f.real("learning_rate", p.learning_rate, {0.0, 1.0}, "1", "model interpolation factor (1.1)");
  f.boolean("use_tcb_mask", p.use_tcb_mask, "weight samples by the TCB screening mask (1.3)");
  f.boolean("use_scale", p.use_scale, "estimate scale by a parabola fit (1.4)");
}

}  // namespace followd::track
