// SPDX-License-Identifier: Apache-2.0
#pragma once
// Scripted stand-ins for the tracker, detector, re-acquirer and control law,
// so the state machine is tested on its own logic.
#include <deque>
#include <optional>
#include <vector>

#include "guider/ports.hpp"
#include "guider/vision_worker.hpp"

namespace followd::guider::testing {

class FakeTracker final : public track::Tracker {
 public:
  bool init(const cv::Mat&, const core::Box& box) override {
    inits.push_back(box);
    current = track::TrackResult{box, 0.9, 12.0, false};
    return accept_init;
  }
  track::TrackResult update(const cv::Mat&) override {
    ++updates;
    if (!script.empty()) {
      current = script.front();
      script.pop_front();
    }
    return current;
  }
  [[nodiscard]] std::string name() const override { return "fake"; }
  void camera_moved(core::Point2 scene_shift_px) override { camera_moves.push_back(scene_shift_px); }
  bool rescale(const cv::Mat&, const core::Box& box) override {
    rescales.push_back(box);
    if (accept_rescale) current.box = box;
    return accept_rescale;
  }

  bool accept_init = true;
  bool accept_rescale = true;
  std::vector<core::Box> rescales;
  std::vector<core::Box> inits;
  std::vector<core::Point2> camera_moves;  ///< camera_moved() calls, in order
  std::deque<track::TrackResult> script;   ///< next results; then the last one repeats
  track::TrackResult current{};
  int updates = 0;
};

class FakeDetector final : public PersonDetector {
 public:
  void detect(const cv::Mat&, std::vector<core::Box>& out) override {
    ++calls;
    out = people;
  }
  std::vector<core::Box> people;
  int calls = 0;
};

class FakeReacquirer final : public Reacquirer {
 public:
  std::optional<core::Box> search(const cv::Mat&, double seconds_lost, double ego_px,
                                  double travel_m) override {
    ++searches;
    last_seconds_lost = seconds_lost;
    last_ego_px = ego_px;
    last_travel_m = travel_m;
    return found;
  }
  [[nodiscard]] core::Side search_side() const override { return side; }
  [[nodiscard]] std::optional<core::Point2> pending_candidate() const override { return pending; }
  [[nodiscard]] std::optional<core::Point2> search_aim() const override { return aim; }
  [[nodiscard]] bool confirming() const override { return confirming_now; }

  int searches = 0;
  bool confirming_now = false;          ///< a candidate passed every rule on the last search (confirming())
  std::optional<core::Point2> pending;  ///< the candidate being confirmed, reported after each search
  std::optional<core::Point2> aim;      ///< the predicted place, reported after each search
  double last_seconds_lost = -1.0;
  double last_ego_px = 0.0;
  double last_travel_m = 0.0;
  std::optional<core::Box> found;
  core::Side side = core::Side::kUnknown;
};

/// Declares the target lost when the peak is under 0.3; counts starts.
class FakeLossJudge final : public LossJudge {
 public:
  void start(const cv::Mat&, const core::Box& b) override { starts.push_back(b); }
  const char* judge(const cv::Mat&, const track::TrackResult& r, core::Timestamp, double heading_px,
                    double travel_m) override {
    ++judged;
    last_heading_px = heading_px;
    last_travel_m = travel_m;
    return r.peak < 0.3 ? "weak response" : nullptr;
  }
  std::optional<core::Box> rescale_request() override {
    auto r = rescale_to;
    rescale_to.reset();
    return r;
  }
  void rescaled(const core::Box& b) override { rescaled_to.push_back(b); }
  std::optional<core::Box> rescale_to;  ///< asked for once, after the next judge()
  std::vector<core::Box> rescaled_to;
  std::vector<core::Box> starts;
  int judged = 0;
  double last_heading_px = 0.0;
  double last_travel_m = 0.0;
};

/// Drives forward in kFollow, turns in kSearch, stops otherwise; latches an
/// obstacle stop when the range reads under 0.5 m until clear_latch.
class FakeLaw final : public MotionLaw {
 public:
  MotionOutput step(const MotionInput& in) noexcept override {
    last = in;
    ++steps;
    if (in.clear_latch) latched = false;
    bool obstacle = false;
    bool path_clear = true;  // like the law: no echo within a full-speed stop distance (here 1 m)
    for (const auto& r : in.ranges) {
      if (r.valid && r.range_m < 0.5) obstacle = latched = true;
      if (r.valid && r.range_m < 1.0) path_clear = false;
    }
    MotionOutput out;
    out.obstacle = obstacle;
    out.path_clear = path_clear;
    if (latched) {
      out.latched = true;
      out.stop_reason = "obstacle";
    } else if (in.mode == MotionMode::kFollow) {
      out.twist = {0.5, 0.0};
      out.wheels = {5.0, 5.0};
    } else if (in.mode == MotionMode::kSearch) {
      out.twist = {0.0, in.target.search_side == core::Side::kLeft ? 0.5 : -0.5};
    } else {
      out.stop_reason = "no target";
    }
    // Like the real law: the measured yaw rate when the feedback is valid
    // (here a scripted value), else the commanded one.
    out.yaw_rate_rad_s = in.feedback_valid ? measured_yaw_rate_rad_s : out.twist.angular_rad_s;
    out.speed_m_s = in.feedback_valid ? measured_speed_m_s : out.twist.linear_m_s;
    return out;
  }
  double measured_yaw_rate_rad_s = 0.0;
  double measured_speed_m_s = 0.0;
  MotionInput last{};
  int steps = 0;
  bool latched = false;
};

/// A blank frame stamped `t_s` seconds with sequence number `seq`.
inline hal::Frame frame_at(double t_s, std::uint64_t seq, int w = 640, int h = 480) {
  hal::Frame f;
  f.image = cv::Mat(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  f.stamp = core::from_ns(static_cast<std::int64_t>(t_s * 1e9));
  f.seq = seq;
  return f;
}

}  // namespace followd::guider::testing
