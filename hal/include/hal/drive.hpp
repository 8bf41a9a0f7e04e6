// SPDX-License-Identifier: Apache-2.0
#pragma once
#include <cstdint>

#include "core/geometry.hpp"
#include "core/time.hpp"
#include "hal/lifecycle.hpp"

namespace followd::hal {

struct WheelState {
  double velocity_rad_s = 0.0;
  double position_rad = 0.0;
  bool fault = false;
  std::uint32_t fault_code = 0;  ///< device-specific (EMCY code, fault word)
};

struct DriveFeedback {
  WheelState left{};
  WheelState right{};
  core::Timestamp stamp{};  ///< when the feedback was sampled / received
};

/// Two-wheel differential drive. command() is real-time safe.
class Drive : public Lifecycle {
 public:
  /// Sends wheel velocities (rad/s, positive forward). Non-blocking.
  virtual Status command(const core::WheelCommand& cmd) = 0;
  /// Latest feedback; kNoData when nothing has arrived since activation.
  virtual Status feedback(DriveFeedback& out) = 0;
  /// Asks the drives to leave a fault state (operator action).
  virtual Status clear_faults() = 0;
};

}  // namespace followd::hal
