// SPDX-License-Identifier: Apache-2.0
#pragma once
// The real control law behind the guider's MotionLaw port: servo::Controller
// (IBVS PI, limits, obstacle stop). Maps the guider's motion modes to the
// controller's intents and its stop reasons to static text.
//
//   guider::ServoControllerLaw law(cfg.servo, cfg.camera, cfg.robot);
//   guider::ServoStage stage(cfg.guider, law);
#include "core/camera_model.hpp"
#include "guider/ports.hpp"
#include "servo/controller.hpp"

namespace followd::guider {

class ServoControllerLaw final : public MotionLaw {
 public:
  ServoControllerLaw(const servo::ServoParams& servo, const core::CameraParams& camera,
                     const core::RobotParams& robot) noexcept
      : controller_(servo, camera, robot), robot_(robot) {}

  MotionOutput step(const MotionInput& in) noexcept override;
  [[nodiscard]] const servo::StepOutput& last() const noexcept { return last_; }
  /// The controller itself, for start-up checks of its set point (framing).
  [[nodiscard]] const servo::Controller& controller() const noexcept { return controller_; }

 private:
  servo::Controller controller_;
  core::RobotParams robot_;
  servo::StepOutput last_{};
};

}  // namespace followd::guider
