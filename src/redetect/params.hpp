// SPDX-License-Identifier: Apache-2.0
#pragma once
// Re-detection parameters (method.md section 2). Defaults live here only.
#include "core/fields.hpp"

namespace followd::redetect {

struct RedetectParams {
  double accept_threshold = 0.25;  ///< rule 3 epsilon_j: minimum memory response to accept
  double budget_ms = 30.0;         ///< longest a detection pass may hold the vision worker
};

void describe(core::FieldVisitor& f, RedetectParams& p);

}  // namespace followd::redetect
