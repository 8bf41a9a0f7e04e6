// SPDX-License-Identifier: Apache-2.0
#pragma once
// Hardware lifecycle shared by every device (after ros2_control):
// configure (open, check, no motion) -> activate (may move / stream) ->
// deactivate (safe state). Writing while inactive is refused with kNotActive.
#include "hal/status.hpp"

namespace followd::hal {

class Lifecycle {
 public:
  virtual ~Lifecycle() = default;
  /// Opens and checks the device. Not real-time; may block for seconds.
  virtual Status configure() = 0;
  /// Enables the device (drives energised, camera streaming).
  virtual Status activate() = 0;
  /// Brings the device to its safe state (drives stopped, disabled). Idempotent.
  virtual Status deactivate() = 0;
};

}  // namespace followd::hal
