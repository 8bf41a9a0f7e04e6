// SPDX-License-Identifier: Apache-2.0
#include "redetect/params.hpp"

namespace followd::redetect {

void describe(core::FieldVisitor& f, RedetectParams& p) {
  f.real("accept_threshold", p.accept_threshold, {0.0, 1.0}, "1",
         "rule 3: minimum response of a candidate against the memory");
  f.real("budget_ms", p.budget_ms, {1.0, 1000.0}, "ms", "time budget of one detection pass");
}

}  // namespace followd::redetect
