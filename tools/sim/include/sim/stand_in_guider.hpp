// SPDX-License-Identifier: Apache-2.0
#pragma once
// TEMPORARY stand-in for the daemon's stepped pipeline, used only until
// app::Pipeline's step() mode is on main. The servo is the product's
// (servo::Controller: IBVS PI, limits, safety); the tracker is OpenCV's
// KCF (not followd's KCF + TCB) and the state machine is two states
// (follow / search), with no re-detection. Results with it are not the
// product's guider.
#include <memory>

#include "servo/params.hpp"
#include "sim/runner.hpp"

namespace followd::sim {

[[nodiscard]] std::unique_ptr<SteppedGuider> make_stand_in_guider(SimDevices& devices,
                                                                  const core::CameraParams& camera,
                                                                  const core::RobotParams& robot,
                                                                  const servo::ServoParams& servo);

}  // namespace followd::sim
