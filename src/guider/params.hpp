// SPDX-License-Identifier: Apache-2.0
#pragma once
// Follow state machine parameters. Defaults live here only.
#include "core/fields.hpp"

namespace followd::guider {

struct GuiderParams {
  double search_timeout_s = 8.0;   ///< LOST/SEARCH longer than this -> STOPPED
  int acquire_confirm_frames = 5;  ///< frames a detected person must persist before FOLLOW
};

void describe(core::FieldVisitor& f, GuiderParams& p);

}  // namespace followd::guider
