// SPDX-License-Identifier: Apache-2.0
#pragma once
// A simulated two-wheel drive: each wheel follows its commanded velocity with
// a first-order lag (time constant `tau_s`), integrated on the given Clock so
// a SteppedClock gives reproducible feedback. Honours the lifecycle (commands
// refused unless active, deactivate ramps the target to zero) and a command
// time-out like a real drive's (no command for `command_timeout_s` -> target
// zero, the drive's own safety stop). Faults can be injected.
//
//   hal::sim::SimDrive drive(clock);
//   (void)drive.configure(); (void)drive.activate();
//   (void)drive.command({2.0, 2.0});
//   hal::DriveFeedback fb;  (void)drive.feedback(fb);   // velocities lag toward 2 rad/s
#include <atomic>

#include "hal/clock.hpp"
#include "hal/drive.hpp"

namespace followd::hal::sim {

struct SimDriveParams {
  double tau_s = 0.05;             ///< wheel velocity time constant
  double command_timeout_s = 0.2;  ///< no command for this long: target zero
  double max_wheel_rad_s = 30.0;   ///< commands are clamped to this
};

class SimDrive final : public Drive {
 public:
  explicit SimDrive(Clock& clock, SimDriveParams p = {}) : clock_(clock), p_(p) {}

  Status configure() override;
  Status activate() override;
  Status deactivate() override;
  /// Real-time safe. kNotActive unless active, kDeviceFault while a fault is injected.
  Status command(const core::WheelCommand& cmd) override;
  /// Real-time safe; advances the plant to clock.now() first.
  Status feedback(DriveFeedback& out) override;
  Status clear_faults() override;

  /// Fault injection (any thread): the drive reports a fault and coasts to zero.
  void inject_fault(bool on) noexcept { fault_.store(on, std::memory_order_relaxed); }
  /// Commands received while active (for tests).
  [[nodiscard]] std::uint64_t commands() const noexcept { return commands_; }
  [[nodiscard]] core::WheelCommand last_command() const noexcept { return target_; }
  [[nodiscard]] bool active() const noexcept { return active_; }

 private:
  void advance(core::Timestamp now) noexcept;

  Clock& clock_;
  SimDriveParams p_;
  bool configured_ = false;
  bool active_ = false;
  std::atomic<bool> fault_{false};
  core::WheelCommand target_{};
  core::Timestamp last_command_{};
  core::Timestamp last_update_{};
  DriveFeedback state_{};
  std::uint64_t commands_ = 0;
};

}  // namespace followd::hal::sim
