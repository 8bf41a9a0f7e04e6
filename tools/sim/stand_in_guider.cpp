// SPDX-License-Identifier: Apache-2.0
#include "sim/stand_in_guider.hpp"

#include <array>
#include <cmath>

#include <opencv2/tracking.hpp>

#include "servo/controller.hpp"

namespace followd::sim {
namespace {

class StandInGuider final : public SteppedGuider {
 public:
  StandInGuider(SimDevices& d, const core::CameraParams& cam, const core::RobotParams& robot,
                const servo::ServoParams& servo)
      : d_(d), cam_(cam), servo_(servo, cam, robot) {
    (void)d_.camera.activate();
    (void)d_.drive.activate();
    (void)d_.range.configure();
    (void)d_.range.activate();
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
    const std::size_t n = std::min(d_.range.sensor_count(), ranges_.size());
    for (std::size_t i = 0; i < n; ++i) (void)d_.range.measure(i, ranges_[i]);
    servo::StepInput in;
    in.now = now;
    if (m_.state != core::TargetState::kNone) in.measurement = m_;
    in.ranges = {ranges_.data(), n};
    in.intent = m_.state == core::TargetState::kTracking ? servo::Intent::kFollow
                : m_.state == core::TargetState::kLost   ? servo::Intent::kSearch
                                                         : servo::Intent::kStop;
    in.search_side = m_.search_side;
    last_ = servo_.step(in);
    (void)d_.drive.command(last_.wheels);
  }

  [[nodiscard]] core::Measurement measurement() const override { return m_; }
  [[nodiscard]] std::string state_name() const override {
    const std::string s = m_.state == core::TargetState::kTracking ? "FOLLOW"
                          : m_.state == core::TargetState::kLost   ? "SEARCH"
                                                                   : "IDLE";
    return s + "/" + std::string(servo::to_string(last_.mode)) + "/" +
           std::string(servo::to_string(last_.stop_reason));
  }

 private:
  void on_frame(const hal::Frame& f) {
    m_.capture_stamp = f.stamp;
    m_.frame_seq = f.seq;
    if (pending_) {
      tracker_ = cv::TrackerKCF::create();
      tracker_->init(f.image,
                     cv::Rect(cv::Rect2d(pending_->x_px, pending_->y_px, pending_->w_px, pending_->h_px)));
      m_.box = *pending_;
      m_.state = core::TargetState::kTracking;
      pending_.reset();
      return;
    }
    if (!tracker_) return;
    cv::Rect r;
    if (tracker_->update(f.image, r)) {
      const core::Box b{static_cast<double>(r.x), static_cast<double>(r.y), static_cast<double>(r.width),
                        static_cast<double>(r.height)};
      const double c = b.center().x_px;
      m_.search_side = c < cam_.cx_px ? core::Side::kLeft : core::Side::kRight;
      m_.box = b;
      m_.state = core::TargetState::kTracking;
    } else {
      m_.state = core::TargetState::kLost;
    }
  }

  SimDevices& d_;
  core::CameraParams cam_;
  servo::Controller servo_;
  servo::StepOutput last_{};
  std::array<core::RangeReading, 8> ranges_{};
  cv::Ptr<cv::Tracker> tracker_;
  std::optional<core::Box> pending_;
  core::Measurement m_;
  core::Timestamp next_frame_{};
};

}  // namespace

std::unique_ptr<SteppedGuider> make_stand_in_guider(SimDevices& devices, const core::CameraParams& camera,
                                                    const core::RobotParams& robot,
                                                    const servo::ServoParams& servo) {
  return std::make_unique<StandInGuider>(devices, camera, robot, servo);
}

}  // namespace followd::sim
