// SPDX-License-Identifier: Apache-2.0
#pragma once
// A closed-loop rig for the whole guider: the stepped app::Pipeline (vision
// worker, servo stage, servo::Controller) drives a simulated drive, and the
// robot's rotation, integrated from the drive's wheel speeds, pans the camera
// over a wide panorama (x_image = x_pano - x0, x0 = centre - fx * heading -
// width / 2: turning left, CCW, moves the scene right). Only rotation is
// simulated: the forward motion does not change the view.
#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "app/config.hpp"
#include "app/pipeline.hpp"
#include "guider/servo_law.hpp"
#include "hal/camera.hpp"
#include "hal/sim/sim_drive.hpp"
#include "hal/sim/stepped_clock.hpp"
#include "servo/diff_drive.hpp"

namespace followd::guider::testing {

/// Frames at the camera's rate from `render(now)`, on the stepped clock.
class RenderedCamera final : public hal::Camera {
 public:
  RenderedCamera(hal::Clock& clock, double rate_hz, std::function<cv::Mat(core::Timestamp)> render)
      : clock_(clock), period_(core::from_seconds(1.0 / rate_hz)), render_(std::move(render)) {}
  hal::Status configure() override { return hal::Status::kOk; }
  hal::Status activate() override {
    next_ = clock_.now();
    return hal::Status::kOk;
  }
  hal::Status deactivate() override { return hal::Status::kOk; }
  std::optional<hal::Frame> grab(core::Duration) override {
    if (clock_.now() < next_) return std::nullopt;
    next_ += period_;
    return hal::Frame{render_(clock_.now()), clock_.now(), seq_++};
  }
  [[nodiscard]] std::uint64_t dropped_frames() const override { return 0; }

 private:
  hal::Clock& clock_;
  core::Duration period_;
  std::function<cv::Mat(core::Timestamp)> render_;
  core::Timestamp next_{};
  std::uint64_t seq_ = 0;
};

/// 320x240 camera with the default 60 deg field of view (fx = 277 px).
inline app::Config small_camera_config() {
  app::Config cfg;
  cfg.camera.width_px = 320;
  cfg.camera.height_px = 240;
  cfg.camera.fx_px = cfg.camera.fy_px = 277.0;
  cfg.camera.cx_px = 159.5;
  cfg.camera.cy_px = 119.5;
  return cfg;
}

/// The guider's stages over borrowed vision parts, run in closed loop.
class ClosedLoop {
 public:
  using Render = std::function<cv::Mat(core::Timestamp now, double x0_px)>;

  ClosedLoop(const app::Config& cfg, VisionParts parts, double pano_center_px, Render render)
      : cfg_(cfg),
        pano_center_px_(pano_center_px),
        camera_(clock_, cfg.camera.rate_hz,
                [this, render](core::Timestamp now) { return render(now, x0_px()); }),
        drive_(clock_),
        vision_(cfg.guider, cfg.camera, parts),
        law_(app::servo_params(cfg), cfg.camera, cfg.robot),
        stage_(cfg.guider, law_),
        pipeline_(cfg.daemon, {camera_, drive_, nullptr, clock_}, vision_, stage_,
                  law_.controller().period()) {}

  [[nodiscard]] bool bring_up() {
    std::string error;
    return pipeline_.bring_up(error);
  }
  [[nodiscard]] Refusal start(const core::Box& box) {
    return pipeline_.command({CommandKind::kStart, true, box});
  }
  /// One servo period; integrates the robot's rotation from the drive.
  app::StepResult step() {
    app::StepResult r = pipeline_.step();
    hal::DriveFeedback fb;
    if (drive_.feedback(fb) == hal::Status::kOk) {
      const core::Twist t =
          servo::twist_from_wheels({fb.left.velocity_rad_s, fb.right.velocity_rad_s}, cfg_.robot);
      heading_rad_ += t.angular_rad_s * core::to_seconds(clock_.now() - last_);
    }
    last_ = clock_.now();
    Transition t;
    while (pipeline_.pop_transition(t)) transitions_.push_back(t);
    app::FrameRecord rec;
    while (pipeline_.pop_record(rec)) {
    }
    return r;
  }
  /// Seconds since the rig started.
  [[nodiscard]] double t_s() const { return core::to_seconds(clock_.now() - t0_); }
  [[nodiscard]] double heading_rad() const { return heading_rad_; }
  /// Panorama column at the image's left edge.
  [[nodiscard]] double x0_px() const {
    return pano_center_px_ - cfg_.camera.fx_px * heading_rad_ - 0.5 * cfg_.camera.width_px;
  }
  [[nodiscard]] const std::vector<Transition>& transitions() const { return transitions_; }

 private:
  app::Config cfg_;
  double pano_center_px_;
  hal::sim::SteppedClock clock_;
  core::Timestamp t0_ = clock_.now();
  core::Timestamp last_ = clock_.now();
  double heading_rad_ = 0.0;
  RenderedCamera camera_;
  hal::sim::SimDrive drive_;
  VisionWorker vision_;
  ServoControllerLaw law_;
  ServoStage stage_;
  app::Pipeline pipeline_;
  std::vector<Transition> transitions_;
};

}  // namespace followd::guider::testing
