// SPDX-License-Identifier: Apache-2.0
#pragma once
// TEMPORARY stand-in for the daemon's stepped pipeline, used only until
// app::Pipeline's step() mode is on main: OpenCV's KCF and a proportional
// follow law. It is NOT the product (no TCB, no re-detection, no IBVS);
// the simulator's results with it say nothing about followd's guider.
#include <memory>

#include "sim/runner.hpp"

namespace followd::sim {

[[nodiscard]] std::unique_ptr<SteppedGuider> make_stand_in_guider(SimDevices& devices,
                                                                  const core::CameraParams& camera,
                                                                  const core::RobotParams& robot,
                                                                  double follow_distance_m);

}  // namespace followd::sim
