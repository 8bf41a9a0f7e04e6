// SPDX-License-Identifier: Apache-2.0
#include "sim/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "core/statistics.hpp"

namespace followd::sim {

bool Metrics::whole_in_image(const core::Box& b) const {
  // True boxes arrive clipped to the image: a clipped one touches the border.
  constexpr double kEdge_px = 0.5;
  return b.x_px > kEdge_px && b.y_px > kEdge_px && b.right_px() < image_w_ - kEdge_px &&
         b.bottom_px() < image_h_ - kEdge_px;
}

void Metrics::tick(const Pose2& robot, Vec2 camera, Vec2 target, double obstacle_clear, double people_clear,
                   double body_speed, double dt) {
  const double d = std::hypot(target.x - camera.x, target.y - camera.y);
  distances_.push_back(d);
  if (std::abs(d - follow_m_) <= band_m_) ++in_band_;
  ++ticks_;
  min_obstacle_ = std::min(min_obstacle_, obstacle_clear);
  min_people_ = std::min(min_people_, people_clear);
  const bool contact = std::min(obstacle_clear, people_clear) < kCollision_m;
  if (contact && !in_contact_) {
    ++collisions_;
    // Simulated people walk their waypoints whatever the robot does: a
    // person walking into a robot standing still is counted apart as well.
    if (std::abs(body_speed) < kRest_m_s) ++collisions_at_rest_;
  }
  in_contact_ = contact;
  if (have_prev_) {
    path_m_ += std::hypot(robot.x_m - prev_.x_m, robot.y_m - prev_.y_m);
    const double accel = (body_speed - prev_speed_) / dt;
    peak_accel_ = std::max(peak_accel_, std::abs(accel));
    if (have_accel_) peak_jerk_ = std::max(peak_jerk_, std::abs(accel - prev_accel_) / dt);
    prev_accel_ = accel;
    have_accel_ = true;
  }
  prev_ = robot;
  prev_speed_ = body_speed;
  have_prev_ = true;
}

void Metrics::frame(double t, const guider::VisionOutput& v, const std::optional<core::Box>& target_box,
                    const std::vector<std::optional<core::Box>>& other_boxes, double visibility) {
  ++frames_;
  ++state_frames_[std::string(guider::to_string(v.state))];
  if (visibility >= kInView) ++in_view_frames_;
  min_visibility_ = std::min(min_visibility_, visibility);
  const core::Measurement& m = v.measurement;
  // Following = FOLLOW with a tracking measurement: what the servo steers by.
  const bool tracking = v.state == guider::State::kFollow && m.state == core::TargetState::kTracking;
  const double iou_target = target_box ? core::iou(m.box, *target_box) : 0.0;
  double iou_other = 0.0;
  for (const auto& b : other_boxes)
    if (b) iou_other = std::max(iou_other, core::iou(m.box, *b));
  const bool on_target = tracking && iou_target >= kOnTargetIou;
  if (tracking && target_box && iou_target >= kOffTargetIou && whole_in_image(*target_box))
    height_ratios_.push_back(m.box.h_px / target_box->h_px);
  if (tracking) {
    ++tracking_frames_;
    if (on_target) ++on_target_frames_;
    if (iou_target < kOffTargetIou) {
      ++off_target_frames_;
      if (iou_other >= kOnTargetIou) ++distractor_frames_;
    }
  }
  // Lost / recovered: the guider leaving FOLLOW for anything but a stop by the operator.
  if (prev_tracking_ && !tracking) {
    ++lost_events_;
    awaiting_recovery_ = true;
  }
  if (awaiting_recovery_ && on_target) {
    ++recovered_events_;
    awaiting_recovery_ = false;
  }
  prev_tracking_ = tracking;
  // Ground-truth out-of-view events.
  if (!out_of_view_ && visibility < kOutOfView && frames_ > 15) {
    out_of_view_ = true;
    events_.push_back({t, -1.0, -1.0});
  } else if (out_of_view_) {
    OutOfViewEvent& e = events_.back();
    if (e.back_s < 0.0 && visibility >= kBackInView) e.back_s = t;
    if (e.back_s >= 0.0 && e.recovered_s < 0.0 && on_target) e.recovered_s = t;
    // The event closes once recovered, or when the recovery window has passed.
    if (e.back_s >= 0.0 && (e.recovered_s >= 0.0 || t - e.back_s > kRecoverWindow_s)) out_of_view_ = false;
  }
}

void Metrics::still(double t, double linear_m_s, double angular_rad_s) {
  final_speed_ = linear_m_s;
  final_turn_ = angular_rad_s;
  if (std::abs(linear_m_s) > kRest_m_s || std::abs(angular_rad_s) > kRest_rad_s) moving_until_ = t;
}

nlohmann::json Metrics::json(double end_s, double wall_s) const {
  const double sim_s = end_s - start_s_;
  double sum = 0.0;
  for (double d : distances_) sum += d;
  nlohmann::json events = nlohmann::json::array();
  int short_events = 0, short_recovered = 0;
  for (const auto& e : events_) {
    const double away = e.back_s >= 0.0 ? e.back_s - e.start_s : -1.0;
    const bool short_one = away >= 0.0 && away <= kReturnWindow_s;
    const bool recovered = e.recovered_s >= 0.0;
    short_events += short_one ? 1 : 0;
    short_recovered += short_one && recovered ? 1 : 0;
    events.push_back({{"start_s", e.start_s},
                      {"out_of_view_s", away},
                      {"recovered", recovered},
                      {"recovery_s", recovered ? e.recovered_s - e.back_s : -1.0}});
  }
  const auto frac = [](std::size_t a, std::size_t b) {
    return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
  };
  return {
      {"within_band", frac(in_band_, ticks_)},
      {"band_m", {follow_m_ - band_m_, follow_m_ + band_m_}},
      {"collisions", collisions_},
      {"collisions_at_rest", collisions_at_rest_},
      {"distractor_frames", distractor_frames_},
      {"off_target_frames", off_target_frames_},
      {"tracking_frames", tracking_frames_},
      {"on_target_frames", on_target_frames_},
      {"frames", frames_},
      {"in_view", frac(in_view_frames_, frames_)},
      {"min_target_visibility", min_visibility_},
      {"lost_events", lost_events_},
      {"recovered_events", recovered_events_},
      {"out_of_view_events", events},
      {"short_out_of_view_events", short_events},
      {"short_out_of_view_recovered", short_recovered},
      {"distance_mean_m", distances_.empty() ? 0.0 : sum / static_cast<double>(distances_.size())},
      {"distance_p95_m", core::percentile(distances_, 0.95)},
      {"distance_max_m", core::percentile(distances_, 1.0)},
      {"min_clearance_obstacles_m", min_obstacle_},
      {"min_clearance_people_m", min_people_},
      {"peak_accel_m_s2", peak_accel_},
      {"peak_jerk_m_s3", peak_jerk_},
      {"path_m", path_m_},
      {"box_height_ratio_frames", height_ratios_.size()},
      {"box_height_ratio_median", core::percentile(height_ratios_, 0.5)},
      {"box_height_ratio_p05", core::percentile(height_ratios_, 0.05)},
      {"box_height_ratio_p95", core::percentile(height_ratios_, 0.95)},
      {"frames_by_state", state_frames_},
      {"final_speed_m_s", final_speed_},
      {"final_turn_rad_s", final_turn_},
      {"at_rest_for_s", end_s - moving_until_},
      {"start_s", start_s_},
      {"sim_seconds", sim_s},
      {"wall_seconds", wall_s},
      {"speedup", wall_s > 0.0 ? sim_s / wall_s : 0.0},
  };
}

}  // namespace followd::sim
