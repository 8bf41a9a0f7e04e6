// SPDX-License-Identifier: Apache-2.0
#pragma once
// Hardware lifecycle shared by every device (after ros2_control):
// configure (open, check, no motion) -> activate (may move / stream) ->
// deactivate (safe state). Writing while inactive is refused with kNotActive.
#include <vector>

#include "core/rt_thread.hpp"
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
  /// The threads the device runs itself (the CANopen master's fl-canopen)
  /// with what the kernel granted them; empty for most devices and before
  /// configure(). The daemon judges them with its own threads
  /// (daemon.require_realtime): a device never decides that itself.
  [[nodiscard]] virtual std::vector<core::RtReport> thread_reports() const { return {}; }
};

}  // namespace followd::hal
