// SPDX-License-Identifier: Apache-2.0
#include "guider/params.hpp"

namespace followd::guider {

void describe(core::FieldVisitor& f, GuiderParams& p) {
  f.real("search_timeout_s", p.search_timeout_s, {0.5, 120.0}, "s",
         "time in LOST/SEARCH before the robot stops and reports the target lost");
  f.integer("acquire_confirm_frames", p.acquire_confirm_frames, {1, 100}, "frames",
            "frames a detected person must persist before following starts");
}

}  // namespace followd::guider
