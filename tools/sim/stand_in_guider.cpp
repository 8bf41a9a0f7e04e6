// SPDX-License-Identifier: Apache-2.0
#include "sim/stand_in_guider.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/tracking.hpp>

namespace followd::sim {
namespace {

class StandInGuider final : public SteppedGuider {
 public:
  StandInGuider(SimDevices& d, const core::CameraParams& cam, const core::RobotParams& robot,
                double follow_m)
      : d_(d), cam_(cam), robot_(robot), follow_m_(follow_m) {
    (void)d_.camera.activate();
    (void)d_.drive.activate();
  }

  bool start(const core::Box& box) override {
    pending_ = box;
    return box.valid();
  }

  void step() override {
    const core::Timestamp now = d_.clock.now();
    if (now >= next_frame_) {
      next_frame_ = now + core::from_seconds(1.0 / cam_.rate_hz) - core::from_seconds(1e-4);
      if (auto f = d_.camera.grab({})) on_frame(*f);
    }
    servo_tick();
  }

  [[nodiscard]] core::Measurement measurement() const override { return m_; }
  [[nodiscard]] std::string state_name() const override {
    return m_.state == core::TargetState::kTracking ? "FOLLOW" : (m_.state == core::TargetState::kLost ? "LOST" : "IDLE");
  }

 private:
  void on_frame(const hal::Frame& f) {
    m_.capture_stamp = f.stamp;
    m_.frame_seq = f.seq;
    if (pending_) {
      tracker_ = cv::TrackerKCF::create();
      tracker_->init(f.image, cv::Rect(static_cast<int>(pending_->x_px), static_cast<int>(pending_->y_px),
                                       static_cast<int>(pending_->w_px), static_cast<int>(pending_->h_px)));
      m_.box = *pending_;
      m_.state = core::TargetState::kTracking;
      init_h_ = pending_->h_px;
      pending_.reset();
      return;
    }
    if (!tracker_) return;
    cv::Rect r;
    if (tracker_->update(f.image, r)) {
      // OpenCV's KCF keeps the initial size; scale is not estimated.
      m_.box = {static_cast<double>(r.x), static_cast<double>(r.y), static_cast<double>(r.width),
                static_cast<double>(r.height)};
      m_.state = core::TargetState::kTracking;
    } else {
      m_.state = core::TargetState::kLost;
    }
  }

  void servo_tick() {
    core::Twist t{};
    if (m_.state == core::TargetState::kTracking) {
      const double x = (m_.box.center().x_px - cam_.cx_px) / cam_.fx_px;
      // Without a scale estimate, depth from where the box's feet meet the ground.
      const double yb = (m_.box.bottom_px() - cam_.cy_px) / cam_.fy_px;
      const double depth = yb > 0.02 ? cam_.mount_height_m / yb : 6.0;
      t.linear_m_s = std::clamp(0.8 * (depth - follow_m_), -0.3, 1.0);
      t.angular_rad_s = std::clamp(-2.0 * x, -1.5, 1.5);
      (void)init_h_;
    }
    const double b = robot_.track_width_m, r = robot_.wheel_radius_m;
    (void)d_.drive.command({(t.linear_m_s - 0.5 * b * t.angular_rad_s) / r,
                           (t.linear_m_s + 0.5 * b * t.angular_rad_s) / r});
  }

  SimDevices& d_;
  core::CameraParams cam_;
  core::RobotParams robot_;
  double follow_m_;
  cv::Ptr<cv::Tracker> tracker_;
  std::optional<core::Box> pending_;
  core::Measurement m_;
  core::Timestamp next_frame_{};
  double init_h_ = 0.0;
};

}  // namespace

std::unique_ptr<SteppedGuider> make_stand_in_guider(SimDevices& devices,
                                                    const core::CameraParams& camera,
                                                    const core::RobotParams& robot,
                                                    double follow_distance_m) {
  return std::make_unique<StandInGuider>(devices, camera, robot, follow_distance_m);
}

}  // namespace followd::sim
