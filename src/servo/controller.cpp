// SPDX-License-Identifier: Apache-2.0
#include "servo/controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "servo/diff_drive.hpp"

namespace followd::servo {

std::string_view to_string(StopReason r) noexcept {
  switch (r) {
    case StopReason::kNone:
      return "none";
    case StopReason::kEStop:
      return "e_stop";
    case StopReason::kGuiderStop:
      return "guider_stop";
    case StopReason::kProtectiveStop:
      return "protective_stop";
    case StopReason::kNoMeasurement:
      return "no_measurement";
    case StopReason::kStaleMeasurement:
      return "stale_measurement";
    case StopReason::kTargetLost:
      return "target_lost";
    case StopReason::kSearchTimeout:
      return "search_timeout";
    case StopReason::kIllConditioned:
      return "ill_conditioned";
    case StopReason::kInternalFault:
      return "internal_fault";
  }
  return "unknown";
}

std::string_view to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kStopped:
      return "stopped";
    case Mode::kFollowing:
      return "following";
    case Mode::kCloseRange:
      return "close_range";
    case Mode::kRotateInPlace:
      return "rotate_in_place";
    case Mode::kSearching:
      return "searching";
  }
  return "unknown";
}

std::string_view to_string(DepthSource s) noexcept {
  switch (s) {
    case DepthSource::kNone:
      return "none";
    case DepthSource::kBoxHeight:
      return "box_height";
    case DepthSource::kBoxWidth:
      return "box_width";
    case DepthSource::kUltrasonic:
      return "ultrasonic";
  }
  return "unknown";
}

namespace {

/// The trail drive's turn away from an obstacle may go on until its goal
/// lies beside the robot (Controller::trail_drive).
constexpr double kGoalBesideRad = 0.5 * std::numbers::pi;

bool finite(const core::Twist& t) noexcept {
  return std::isfinite(t.linear_m_s) && std::isfinite(t.angular_rad_s);
}

Corners corners_of(const CameraModel& cam, const core::Box& b) noexcept {
  return {cam.normalize({b.x_px, b.y_px}), cam.normalize({b.right_px(), b.y_px}),
          cam.normalize({b.right_px(), b.bottom_px()}), cam.normalize({b.x_px, b.bottom_px()})};
}

}  // namespace

Controller::Controller(const ServoParams& servo, const core::CameraParams& camera,
                       const core::RobotParams& robot) noexcept
    : p_(servo), camera_(camera), robot_(robot), avoid_(servo), trail_(servo.trail_spacing_m) {
  // s*: a person of the assumed size standing on the ground, centred, at the
  // following depth, seen by a camera at mount_height_m (y down).
  const double d = p_.follow_distance_m;
  const double half_w = 0.5 * p_.person_width_m / d;
  const double top = (camera.mount_height_m - p_.person_height_m) / d;
  const double bottom = camera.mount_height_m / d;
  desired_ = {Normalized{-half_w, top}, Normalized{half_w, top}, Normalized{half_w, bottom},
              Normalized{-half_w, bottom}};
  latch_nearest_m_.fill(INFINITY);
  linear_limits_ = {p_.max_linear_m_s, p_.max_linear_accel_m_s2, p_.max_linear_decel_m_s2,
                    p_.max_linear_jerk_m_s3, p_.emergency_decel_m_s2};
  angular_limits_ = {p_.max_angular_rad_s, p_.max_angular_accel_rad_s2, p_.max_angular_accel_rad_s2,
                     p_.max_angular_jerk_rad_s3, p_.emergency_angular_decel_rad_s2};
}

void Controller::reset() noexcept {
  last_now_.reset();
  measurement_.reset();
  ranges_ = {};
  feedback_.reset();
  v_.reset();
  w_.reset();
  reset_follow_state();
  held_since_.reset();
  following_ = false;
  clear_protective_stop();
  avoid_.reset();
  search_start_.reset();
  search_round_ = false;
  search_driven_m_ = 0.0;
  last_bearing_rad_ = 0.0;
  trail_.clear();
  trail_seen_.reset();
  trail_frame_.reset();
  trail_peak_mean_ = 0.0;
  trail_phase_ = TrailPhase::kNone;
  trail_s_ = 0.0;
}

void Controller::reset_follow_state() noexcept {
  integral_.setZero();
  depth_m_ = 0.0;
  rotating_in_place_ = false;
  saturated_v_ = false;
  saturated_w_ = false;
  last_abs_error_.setZero();
  last_frame_stamp_.reset();
  // Until two frames show the errors' trend, assume they shrink on their own:
  // no integration on the first frame after (re-)acquisition.
  converging_v_ = true;
  converging_w_ = true;
}

void Controller::restore_held_integral(core::Timestamp now) noexcept {
  // The person walked on while the robot could not follow (a short loss
  // behind a passer-by, a protective stop for one): their speed is what the
  // integral had learnt. Started empty instead, the law took the whole
  // catch-up from the proportional part and fell behind (crossing seed 1,
  // 16.4-18.3 s: v 0.37 -> 0 after a 0.34 s loss while the person walked on).
  // Never after a long gap (the person may have stopped or turned), and not
  // when an echo lies inside the stop distance at the speed it stands for: a
  // held speed must not carry the robot into the obstacle it stopped for
  // (a wall released by the rest-distance timer is still there).
  if (!held_since_ || core::to_seconds(now - *held_since_) > p_.integral_hold_s) return;
  const double held_speed = std::max(0.0, p_.gain_i * held_integral_v_);
  if (obstacle_inside_stop_distance(std::max(held_speed, std::max(0.0, v_.value())), now)) return;
  integral_(0) = held_integral_v_;
}

double Controller::step_dt(core::Timestamp now) noexcept {
  const double nominal = 1.0 / p_.rate_hz;
  if (!last_now_) {
    last_now_ = now;
    return nominal;
  }
  const double dt = core::to_seconds(now - *last_now_);
  if (!(dt > 0.0)) {
    ++counters_.clock_faults;  // time did not advance: keep the old stamp
    return nominal;
  }
  last_now_ = now;
  if (dt > 10.0 * nominal) {
    ++counters_.clock_faults;  // a stall: do not let one step move the command far
    return 10.0 * nominal;
  }
  return dt;
}

void Controller::accept_inputs(const StepInput& in) noexcept {
  const double future_tolerance_s = 0.05;
  if (in.measurement) {
    const core::Measurement& m = *in.measurement;
    const core::CameraParams& c = camera_.params();
    const double w = c.width_px;
    const double h = c.height_px;
    bool ok = core::to_seconds(m.capture_stamp - in.now) <= future_tolerance_s;
    if (m.state == core::TargetState::kTracking) {
      const core::Box& b = m.box;
      const core::Point2 ctr = b.center();
      // Absurd: larger than 4 images or centred more than an image off-frame.
      ok = ok && b.valid() && b.w_px <= 4.0 * w && b.h_px <= 4.0 * h && ctr.x_px > -w && ctr.x_px < 2.0 * w &&
           ctr.y_px > -h && ctr.y_px < 2.0 * h;
    }
    if (m.has_candidate) {
      // The same bounds for a search candidate's centre (NaN fails them).
      const core::Point2 p = m.candidate;
      ok = ok && p.x_px > -w && p.x_px < 2.0 * w && p.y_px > -h && p.y_px < 2.0 * h;
    }
    if (ok) {
      measurement_ = m;
    } else {
      ++counters_.ignored_measurements;
    }
  }
  for (const core::RangeReading& r : in.ranges) {
    const bool ok =
        r.sensor < kMaxSensors && core::to_seconds(r.stamp - in.now) <= future_tolerance_s &&
        (!r.valid || (std::isfinite(r.range_m) && r.range_m >= 0.0 && r.range_m <= p_.range_max_m));
    if (ok) {
      ranges_[r.sensor] = r;
    } else {
      ++counters_.ignored_ranges;
    }
  }
  if (in.drive_feedback) {
    const core::Twist& t = *in.drive_feedback;
    // Absurd: more than twice the configured limits (the drive cannot do that).
    if (finite(t) && std::abs(t.linear_m_s) <= 2.0 * p_.max_linear_m_s + 0.1 &&
        std::abs(t.angular_rad_s) <= 2.0 * p_.max_angular_rad_s + 0.1) {
      feedback_ = t;
    } else {
      ++counters_.ignored_feedback;
    }
  }
}

double Controller::stop_distance(double v, const core::RangeReading& r, core::Timestamp now) const noexcept {
  // The robot has kept driving since the range was true: for the reading's
  // age (up to a sensor's refresh, ~0.19 s with three sonars in turn) and
  // the median's lag, on top of the loop's own latency. With the latency
  // alone the robot came to rest 0.38-0.42 m from the simulated pillar,
  // under the 0.5 m margin.
  const double age_s = std::max(0.0, core::to_seconds(now - r.stamp));
  const double latency_s = p_.obstacle_latency_s + age_s + p_.range_median_lag_s;
  return v * latency_s + v * v / (2.0 * p_.emergency_decel_m_s2) + p_.obstacle_margin_m;
}

const core::RangeReading* Controller::fresh_range(std::size_t i, core::Timestamp now) const noexcept {
  const auto& r = ranges_[i];
  return r && core::to_seconds(now - r->stamp) <= p_.range_fresh_s ? &*r : nullptr;
}

bool Controller::obstacle_inside_stop_distance(core::Timestamp now) const noexcept {
  // Speed toward the obstacle: the larger of what we command and what the
  // wheels report, so a lagging drive does not shorten the distance.
  double v = std::max(0.0, v_.value());
  if (feedback_) v = std::max(v, feedback_->linear_m_s);
  return obstacle_inside_stop_distance(v, now);
}

bool Controller::obstacle_inside_stop_distance(double v, core::Timestamp now) const noexcept {
  for (std::size_t i = 0; i < ranges_.size(); ++i) {
    const core::RangeReading* r = fresh_range(i, now);
    if (r && r->valid && avoid_.echo_in_path(mount(i), r->range_m, stop_distance(v, *r, now), v, now))
      return true;
  }
  return false;
}

bool Controller::path_clear(core::Timestamp now) const noexcept {
  // An obstacle the robot braked in front of stays inside this distance (it
  // latched inside the stop distance of a lower speed and the robot came
  // nearer); one that walked off leaves it. Every configured sensor must
  // have read since range_fresh_s: a sensor that has not is no evidence.
  for (std::size_t i = 0; i < configured_sensors(); ++i) {
    if (fresh_range(i, now) == nullptr || blocking_path(i, now) != nullptr) return false;
  }
  return true;
}

const core::RangeReading* Controller::blocking_path(std::size_t i, core::Timestamp now) const noexcept {
  const core::RangeReading* r = fresh_range(i, now);
  if (r == nullptr || !r->valid) return nullptr;
  return echo_in_path(mount(i), r->range_m, stop_distance(p_.max_linear_m_s, *r, now), p_.body_half_width_m)
             ? r
             : nullptr;
}

std::size_t Controller::configured_sensors() const noexcept {
  return std::clamp<std::size_t>(p_.range_mounts.size(), 1, kMaxSensors);
}

void Controller::track_latch_echoes(core::Timestamp now) noexcept {
  if (!protective_latched_) {
    latch_nearest_m_.fill(INFINITY);
    return;
  }
  for (std::size_t i = 0; i < configured_sensors(); ++i) {
    if (const core::RangeReading* r = blocking_path(i, now))
      latch_nearest_m_[i] = std::min(latch_nearest_m_[i], r->range_m);
  }
}

bool Controller::moved_off(core::Timestamp now) const noexcept {
  if (!protective_latched_ || !(p_.moved_off_m > 0.0)) return false;
  // A passer-by stepped into the path and on (crossing: the side echo grew
  // 0.68 -> 0.92 m with the robot braked, the front one jumped to the
  // target's 1.8 m): each sensor that saw something in the path measures it
  // farther now. A wall stays where it is; a ping that missed it reads no
  // echo, which is no evidence here (path_clear's wait covers that).
  bool seen = false;
  for (std::size_t i = 0; i < configured_sensors(); ++i) {
    if (!std::isfinite(latch_nearest_m_[i])) continue;
    seen = true;
    const core::RangeReading* r = fresh_range(i, now);
    if (r == nullptr || !r->valid || r->range_m < latch_nearest_m_[i] + p_.moved_off_m) return false;
  }
  return seen;
}

const RangeMount& Controller::mount(std::size_t sensor) const noexcept {
  static const RangeMount straight_ahead{};
  return sensor < p_.range_mounts.size() ? p_.range_mounts[sensor] : straight_ahead;
}

bool echo_in_path(const RangeMount& m, double range_m, double stop_m, double half_width_m) noexcept {
  // Some point of the beam's arc at that range lies ahead within the stop
  // distance (from the sensor, as for the front sensor alone) and within the
  // path's half width of the centre line.
  const std::optional<double> ahead = path_ahead_m(m, range_m, half_width_m);
  return ahead && *ahead < stop_m;
}

std::size_t Controller::fresh_echoes(std::array<Echo, 8>& echoes) const noexcept {
  static_assert(kMaxSensors <= 8);
  std::size_t n = 0;
  for (std::size_t i = 0; i < ranges_.size(); ++i) {
    const auto& r = ranges_[i];
    if (r && r->valid && core::to_seconds(*last_now_ - r->stamp) <= p_.range_fresh_s)
      echoes[n++] = {mount(i), r->range_m};
  }
  return n;
}

void Controller::target_in_view_limits(AvoidInput& in) const noexcept {
  if (!measurement_ || measurement_->state != core::TargetState::kTracking) return;
  const Corners s = corners_of(camera_, measurement_->box);
  const double half = 0.25 * ((s[1].x - s[0].x) + (s[2].x - s[3].x));
  const EdgeTangents edge = camera_.edge_tangents();
  in.in_view_left_rad = std::atan(std::max(0.0, edge.left - half));
  in.in_view_right_rad = std::atan(std::max(0.0, edge.right - half));
}

void Controller::avoid(Command& c, bool latched, bool with_target, double dt, StepOutput& out,
                       std::optional<double> goal_limit_rad) noexcept {
  std::array<Echo, 8> echoes{};
  AvoidInput in;
  in.echoes = {echoes.data(), fresh_echoes(echoes)};
  in.bearing_rad = out.errors.bearing_rad;
  if (with_target) target_in_view_limits(in);
  if (goal_limit_rad) in.in_view_left_rad = in.in_view_right_rad = *goal_limit_rad;
  in.v_m_s = c.v;
  in.w_rad_s = c.w;
  in.latched = latched;
  in.now = *last_now_;
  in.speed_m_s = feedback_ ? feedback_->linear_m_s : v_.value();
  in.turn_rate_rad_s = feedback_ ? feedback_->angular_rad_s : w_.value();
  in.dt_s = dt;
  out.avoidance = avoid_.step(in);
  // A bent axis did not follow the law: it must not integrate toward undoing the bend.
  if (out.avoidance.v_m_s != c.v) bent_v_ = true;
  if (out.avoidance.w_rad_s != c.w) bent_w_ = true;
  c.v = out.avoidance.v_m_s;
  c.w = out.avoidance.w_rad_s;
}

void Controller::search_drive(int side, bool latched, Command& c, double dt, StepOutput& out) noexcept {
  if (!(p_.search_drive_m_s > 0.0)) return;
  if (!search_round_) {
    // The person went out of view behind something only when something near
    // lies ahead or on the side they went: elsewhere the search turns in
    // place as it always did.
    std::array<Echo, 8> echoes{};
    if (!avoid_.hides_toward({echoes.data(), fresh_echoes(echoes)}, side)) return;
    search_round_ = true;
    search_driven_m_ = 0.0;
    avoid_.reset();  // the follow's pass is over: this one is the search's
  }
  const double speed = feedback_ ? feedback_->linear_m_s : v_.value();
  search_driven_m_ += std::max(0.0, speed) * dt;
  if (search_driven_m_ >= p_.search_drive_max_m) return;
  // Drive on while turning toward the search side: beside the obstacle the
  // passing rules hold the turn back until it is passed (and turn away from
  // it when blocked, the approach cap slows for it), then the turn curves
  // round its far side, where the person went. Stood at the corner's kiosk
  // (0.54 m), the turn in place alone never saw behind it.
  c.v = latched ? 0.0 : p_.search_drive_m_s;
  avoid(c, latched, false, dt, out);  // no target: bearing 0, the turn away is not limited by it
}

void Controller::record_trail(double depth_m, double x_normalized, const core::Measurement& m) noexcept {
  const core::Timestamp capture = m.capture_stamp;
  if (trail_frame_ && capture == *trail_frame_) return;  // the same frame again
  trail_frame_ = capture;
  // A trail from an earlier follow (a long loss, a stop) is not where she is.
  if (trail_seen_ && core::to_seconds(capture - *trail_seen_) > p_.trail_max_age_s) {
    trail_.clear();
    trail_peak_mean_ = 0.0;
  }
  // A weak frame (against the recorded ones) is the box on what hides her.
  if (trail_peak_mean_ > 0.0 && m.peak < p_.trail_peak_ratio * trail_peak_mean_) return;
  trail_peak_mean_ = trail_peak_mean_ > 0.0 ? trail_peak_mean_ + 0.05 * (m.peak - trail_peak_mean_) : m.peak;
  trail_seen_ = capture;
  // Her centre: the depth ahead of the camera, the box centre's normalised x
  // times the depth to the right.
  trail_.record(avoid_.pose(), camera_.params().mount_forward_m + depth_m, -depth_m * x_normalized);
}

bool Controller::first_look_done(core::Side side) const noexcept {
  // The image's edge on the search side has swept half a field of view: all
  // that lay within a field of view of where she went out of it, that way,
  // has been in the image (the far side's half, where the search side is
  // not known).
  const EdgeTangents edge = camera_.edge_tangents();
  const double left = std::atan(edge.left);
  const double right = std::atan(edge.right);
  const double half_view = side == core::Side::kLeft    ? left
                           : side == core::Side::kRight ? right
                                                        : std::min(left, right);
  const double turned =
      std::abs(std::remainder(avoid_.pose().yaw_rad - trail_look_yaw_, 2.0 * std::numbers::pi));
  return turned >= half_view;
}

bool Controller::trail_drive(core::Side side, bool latched, Command& c, double dt, StepOutput& out) noexcept {
  const core::PlanarPose& pose = avoid_.pose();
  if (trail_phase_ == TrailPhase::kNone) {
    // Decided when the search starts: a fresh trail whose end is farther
    // than the standoff (otherwise the turn where she was lost is already
    // searching from her last place). The drive waits for the turn in
    // place's first look toward the search side: she often steps out where
    // that turn looks first (from behind a pillar, pillar seed 1: re-found
    // at 19.34 s by the turn; the drive, started at once, turned the other
    // way toward the trail and went round the pillar: SEARCH at the end; the
    // long walk's pillar re-found 7 s late, the walk STOPPED at 247.6 s).
    const bool fresh = trail_seen_ && core::to_seconds(*last_now_ - *trail_seen_) <= p_.trail_max_age_s;
    const bool far = !trail_.empty() && pose.distance_to(trail_.end()) > p_.trail_standoff_m;
    trail_phase_ = p_.trail_speed_m_s > 0.0 && fresh && far ? TrailPhase::kLook : TrailPhase::kOver;
    trail_look_yaw_ = pose.yaw_rad;
  }
  if (trail_phase_ == TrailPhase::kLook) {
    // Nor while a candidate is being confirmed (the turn faces it): that may be her.
    // A candidate being confirmed holds the drive (the search keeps it in
    // view); the re-acquirer's prediction does not: after a no_person loss
    // behind the kiosk it pointed into the kiosk's shadow and held the drive
    // for the whole search (the long walk, 289.6-297.3 s).
    const bool seen_candidate = candidate_bearing(*last_now_) && !measurement_->candidate_is_aim;
    if (!first_look_done(side) || seen_candidate) return false;
    trail_phase_ = TrailPhase::kDrive;
    // From the first point past the nearest that is ahead of the robot and
    // at least the lookahead away: a robot that cut the corner does not turn
    // back to the corner (it pursued her bearing inside her path).
    trail_next_ = trail_.nearest(pose);
    while (trail_next_ + 1 < trail_.size() &&
           (pose.to_robot(trail_.at(trail_next_)).x_m <= 0.0 ||
            pose.distance_to(trail_.at(trail_next_)) < p_.trail_lookahead_m))
      ++trail_next_;
    // Only a trail end the drive can reach within trail_max_s: where she
    // ran off to (gone: faster than the robot, lost metres ahead) is not
    // searched from by a drive that gives up on the way, and its time
    // would only extend the search (gone seed 1 ended SEARCHING so).
    const double way_m = pose.distance_to(trail_.at(trail_next_)) + trail_.length_from(trail_next_);
    if (way_m > p_.trail_speed_m_s * p_.trail_max_s) trail_phase_ = TrailPhase::kOver;
    trail_best_m_ = INFINITY;
    trail_since_best_s_ = 0.0;
    if (trail_phase_ == TrailPhase::kDrive)
      avoid_.reset();  // the follow's pass is over: this one is the drive's
  }
  if (trail_phase_ == TrailPhase::kDrive && pose.distance_to(trail_.end()) <= p_.trail_standoff_m)
    trail_phase_ = TrailPhase::kFace;
  if (trail_phase_ == TrailPhase::kOver || trail_s_ >= p_.trail_max_s) {
    trail_phase_ = TrailPhase::kOver;
    return false;
  }
  c = {};
  if (trail_phase_ == TrailPhase::kFace) {
    // Search from there facing the way she went.
    const std::optional<double> heading = trail_.end_heading(2.0 * p_.trail_spacing_m);
    const double e = heading ? std::remainder(*heading - pose.yaw_rad, 2.0 * std::numbers::pi) : 0.0;
    if (std::abs(e) < 0.1) {
      trail_phase_ = TrailPhase::kOver;
      return false;
    }
    c.w = std::clamp(p_.gain_p * e, -p_.search_rate_rad_s, p_.search_rate_rad_s);
  } else {
    // Pure pursuit along her points: steer for the first one at least the
    // lookahead away, so the drive keeps to where she walked (round the
    // corner she walked round) instead of cutting toward her last place.
    const std::size_t last = trail_.size() - 1;
    while (trail_next_ < last && pose.distance_to(trail_.at(trail_next_)) < p_.trail_lookahead_m)
      ++trail_next_;
    const TrailPoint goal = trail_.at(trail_next_);
    const double way_left_m = pose.distance_to(goal) + trail_.length_from(trail_next_);
    const TrailPoint g = pose.to_robot(goal);
    const double e = std::atan2(g.y_m, g.x_m);  // positive left
    const bool turning_in_place = std::abs(e) > p_.rotate_in_place_bearing_rad;
    // A turn in place toward the goal is the drive's own progress, not a
    // block: counted as stalled, the kiosk's drive (the long walk, 292 s)
    // quit 2.1 m short of her last place while it turned to the goal after a
    // pass. trail_max_s still bounds the whole drive.
    const bool own_turn = turning_in_place && !latched;
    if (way_left_m < trail_best_m_ - 0.1) {
      trail_best_m_ = way_left_m;
      trail_since_best_s_ = 0.0;
    } else if (!own_turn && (trail_since_best_s_ += dt) > p_.trail_stall_s) {
      // Blocked (the stop, obstacle passing): search from here.
      trail_phase_ = TrailPhase::kOver;
      return false;
    }
    c.w = std::clamp(p_.gain_p * e, -p_.search_rate_rad_s, p_.search_rate_rad_s);
    if (!latched && !turning_in_place) {
      // Slows to rest at the standoff from her last place at a fraction of the braking limit.
      const double room_m = std::max(0.0, pose.distance_to(trail_.end()) - p_.trail_standoff_m);
      const double cap = std::sqrt(2.0 * p_.braking_fraction * p_.max_linear_decel_m_s2 * room_m);
      c.v = std::min({p_.trail_speed_m_s * std::cos(e), cap, p_.max_linear_m_s});
    }
    // The ordinary protective stop (the caller's latch, whose clear space
    // explains no echo away nearer than the margin plus the stopping travel
    // from the current speed) and obstacle passing bend it, with the goal's
    // bearing for the target's: a pass that holds the turn toward the goal
    // creeps on past the obstacle instead of holding the robot beside it
    // (corner seed 3 stood so 9 s). The turn away from an obstacle on the
    // goal's side may go on until the goal is beside the robot (no image to
    // keep her in): limited at avoid_max_target_bearing_rad (0.4 rad), a goal
    // already farther toward the obstacle's side (round a corner) turned the
    // robot back toward it and the turn away never cleared the face (the
    // long walk's kiosk, 0.6 m off its east face; the plain-geometry hold
    // then kept it there: with the hold and this limit it still stands,
    // the hold's plain arc against the pass's cleared one). Not yet enough:
    // the turn ends once no beam sees into the berth, with the kiosk's
    // corner just outside the side beam (0.50 m passing it, session 18), and
    // without the hold a drive that curves beside a face toward an unseen
    // corner passes it at 0.48 m (corner seed 2): nothing remembers it.
    out.errors.bearing_rad = -e;
    avoid(c, latched, false, dt, out, kGoalBesideRad);
  }
  trail_s_ += dt;
  out.trail_driving = true;
  return true;
}

double Controller::estimate_depth(const Corners& c, bool close_range, core::Timestamp now, double dt,
                                  DepthSource& source) noexcept {
  // From the box size: Z = H / (y_bottom - y_top) in normalised units (the
  // paper's Z = fy*H/h_px), or from the width when head or feet are cut off.
  double z = 0.0;
  if (close_range) {
    z = p_.person_width_m / (0.5 * ((c[1].x - c[0].x) + (c[2].x - c[3].x)));
    source = DepthSource::kBoxWidth;
  } else {
    z = p_.person_height_m / (0.5 * ((c[3].y - c[0].y) + (c[2].y - c[1].y)));
    source = DepthSource::kBoxHeight;
  }
  // The ultrasonic range is the better depth when fresh and it sees the
  // target (consistent with the box), not something nearer or farther.
  double best = INFINITY;
  for (std::size_t i = 0; i < ranges_.size(); ++i) {
    const core::RangeReading* r = fresh_range(i, now);
    if (r == nullptr || !r->valid) continue;
    // Only a sensor whose beam holds the straight-ahead direction sees the person ahead.
    const RangeMount& m = mount(i);
    if (std::abs(m.yaw_rad) > m.half_cone_rad) continue;
    // The echo is from the person's near surface; the box depth is to their centre.
    const double zr = r->range_m + p_.person_half_depth_m + m.forward_m - camera_.params().mount_forward_m;
    if (std::abs(zr - z) <= p_.range_consistency * z && std::abs(zr - z) < std::abs(best - z)) {
      best = zr;
    }
  }
  if (std::isfinite(best)) {
    z = best;
    source = DepthSource::kUltrasonic;
  }
  z = std::clamp(z, p_.depth_min_m, p_.depth_max_m);
  if (depth_m_ <= 0.0) {
    depth_m_ = z;
  } else {
    depth_m_ += dt / (p_.depth_filter_s + dt) * (z - depth_m_);
  }
  return depth_m_;
}

Controller::Command Controller::servo_law(const StepInput& in, double dt, StepOutput& out) noexcept {
  const core::Measurement& m = *measurement_;
  const core::CameraParams& cam = camera_.params();
  const bool close_range =
      m.box.y_px <= p_.border_margin_px || m.box.bottom_px() >= cam.height_px - p_.border_margin_px;
  TrackingErrors& err = out.errors;
  Corners s = corners_of(camera_, m.box);  // undistorted, normalised, at capture time
  const double z_capture = estimate_depth(s, close_range, in.now, dt, err.depth_source);
  const double a = cam.mount_forward_m;

  // Latency compensation: move the corners (and the depth) by the robot's own
  // motion since capture, J * u * age to first order.
  double z = z_capture;
  const double age_s = std::max(0.0, core::to_seconds(in.now - m.capture_stamp));
  if (in.ego_motion && finite(*in.ego_motion)) {
    const Eigen::Vector2d u(in.ego_motion->linear_m_s, in.ego_motion->angular_rad_s);
    for (std::size_t i = 0; i < 4; ++i) {
      const Eigen::Vector2d ds = robot_point_interaction(s[i], z_capture, a) * u * age_s;
      s[i].x += ds(0);
      s[i].y += ds(1);
    }
    z = std::clamp(z_capture - u(0) * age_s, p_.depth_min_m, p_.depth_max_m);
  }
  const CornerDepths depths{z, z, z, z};

  // u_p = -J+ e (eq. 33), with e = s - s* (eq. 34); in close range only the
  // x rows (width and horizontal centre), the y rows are clipped corners.
  Eigen::Vector2d u_p;
  double condition = 0.0;
  int rank = 0;
  if (close_range) {
    Eigen::Vector4d e;
    for (std::size_t i = 0; i < 4; ++i) e(static_cast<int>(i)) = s[i].x - desired_[i].x;
    const auto pi = pseudo_inverse<4>(corner_x_interaction(s, depths, a), p_.singular_value_min);
    u_p = -pi.pinv * e;
    condition = pi.condition;
    rank = pi.rank;
  } else {
    Eigen::Matrix<double, 8, 1> e;
    for (std::size_t i = 0; i < 4; ++i) {
      e(2 * static_cast<int>(i)) = s[i].x - desired_[i].x;
      e(2 * static_cast<int>(i) + 1) = s[i].y - desired_[i].y;
    }
    const auto pi = pseudo_inverse<8>(corner_interaction(s, depths, a), p_.singular_value_min);
    u_p = -pi.pinv * e;
    condition = pi.condition;
    rank = pi.rank;
  }
  for (std::size_t i = 0; i < 4; ++i) {
    err.feature_error[2 * i] = s[i].x - desired_[i].x;
    err.feature_error[2 * i + 1] = close_range ? 0.0 : s[i].y - desired_[i].y;
  }
  const double xc = 0.25 * (s[0].x + s[1].x + s[2].x + s[3].x);
  err.depth_m = z;
  err.distance_error_m = z - p_.follow_distance_m;
  err.bearing_rad = std::atan(xc);
  err.center_error_px = m.box.center().x_px - cam.cx_px;
  err.condition = condition;
  last_bearing_rad_ = err.bearing_rad;

  if (rank < 2 || !(condition <= p_.condition_max) || !u_p.allFinite()) {
    ++counters_.ill_conditioned;
    out.stop_reason = StopReason::kIllConditioned;
    return {};
  }
  record_trail(z, xc, m);

  // Dead band: on target in depth / bearing means no proportional action.
  if (std::abs(err.distance_error_m) < p_.deadband_distance_m) u_p(0) = 0.0;
  if (std::abs(err.bearing_rad) < p_.deadband_bearing_rad) u_p(1) = 0.0;

  // Rotate in place while the bearing is large (hysteresis: leave at 70 %).
  const double bound = p_.rotate_in_place_bearing_rad;
  rotating_in_place_ = std::abs(err.bearing_rad) > (rotating_in_place_ ? 0.7 * bound : bound);

  // Is each axis's error shrinking about as fast as the robot's own motion
  // would shrink it for a standing person (|d depth/dt| ~ v, |d bearing/dt|
  // ~ w)? Then the person is not moving and integrating would only wind up.
  // Decided once per new frame, from the errors across frames.
  // (Capture-time depth: the latency prediction would add the step phase.)
  const Eigen::Vector2d abs_error(std::abs(z_capture - p_.follow_distance_m), std::abs(u_p(1)));
  if (!last_frame_stamp_ || m.capture_stamp != *last_frame_stamp_) {
    if (last_frame_stamp_) {
      const double span_s = core::to_seconds(m.capture_stamp - *last_frame_stamp_);
      if (span_s > 0.0) {
        const Eigen::Vector2d rate = (abs_error - last_abs_error_) / span_s;
        const double f = p_.integral_converging_fraction;
        converging_v_ = rate(0) < -f * std::abs(v_.value());
        converging_w_ = rate(1) < -f * std::abs(w_.value());
      }
    }
    last_frame_stamp_ = m.capture_stamp;
    last_abs_error_ = abs_error;
  }

  // Integral (eq. 35) with anti-windup: an axis integrates only while its
  // command followed the law last step (no saturation) and its error is not
  // already shrinking fast; the integral is clamped. Approaching a standing
  // person the error shrinks fast, so nothing winds up; behind a walking
  // person the error holds and the integral grows to the person's speed.
  if (!saturated_v_ && !converging_v_ && !rotating_in_place_) {
    integral_(0) += u_p(0) * dt;
  }
  if (rotating_in_place_) integral_(0) = 0.0;
  if (!saturated_w_ && !converging_w_) integral_(1) += u_p(1) * dt;
  if (p_.gain_i > 0.0) {
    const double iv = p_.integral_max_fraction * p_.max_linear_m_s / p_.gain_i;
    const double iw = p_.integral_max_fraction * p_.max_angular_rad_s / p_.gain_i;
    integral_(0) = std::clamp(integral_(0), -iv, iv);
    integral_(1) = std::clamp(integral_(1), -iw, iw);
  }
  const Eigen::Vector2d integral_part = p_.gain_i * integral_;
  err.integral_linear_m_s = integral_part(0);
  err.integral_angular_rad_s = integral_part(1);

  // Proportional part. The approach is capped so the robot can still brake
  // to the goal at a fraction of the deceleration limit, after the distance
  // covered while the jerk limit ramps the braking up. Braking is relative to
  // the integral part, which is the law's estimate of the person's own speed.
  Eigen::Vector2d prop = p_.gain_p * u_p;
  if (u_p(0) > 0.0) {
    const double ramp_s = p_.max_linear_decel_m_s2 / p_.max_linear_jerk_m_s3;
    const double closing_m_s = std::max(0.0, v_.value() - std::max(0.0, integral_part(0)));
    const double room_m = std::max(0.0, err.distance_error_m - closing_m_s * ramp_s);
    const double cap = std::sqrt(2.0 * p_.braking_fraction * p_.max_linear_decel_m_s2 * room_m);
    prop(0) = std::min(prop(0), cap);
  }
  Command c;
  c.v = prop(0) + integral_part(0);
  c.w = prop(1) + integral_part(1);
  if (rotating_in_place_) c.v = 0.0;
  if (!p_.allow_reverse) c.v = std::max(0.0, c.v);
  out.mode = rotating_in_place_ ? Mode::kRotateInPlace : close_range ? Mode::kCloseRange : Mode::kFollowing;
  return c;
}

void Controller::shape(const Command& c, double dt, StepOutput& out) noexcept {
  if (c.immediate) {
    v_.reset();
    w_.reset();
  } else {
    // Saturate the target on the wheels first (scaling both keeps the
    // curvature), so the rate limiters steer toward a reachable command.
    const core::Twist clamped{std::clamp(c.v, -p_.max_linear_m_s, p_.max_linear_m_s),
                              std::clamp(c.w, -p_.max_angular_rad_s, p_.max_angular_rad_s)};
    const core::Twist target =
        twist_from_wheels(saturate_wheels(wheels_from_twist(clamped, robot_), p_.max_wheel_rad_s), robot_);
    v_.step(target.linear_m_s, linear_limits_, dt, c.emergency || c.emergency_linear);
    w_.step(target.angular_rad_s, angular_limits_, dt, c.emergency);
  }
  if (!p_.allow_reverse && v_.value() < 0.0) v_.override_value(0.0, dt);  // settling undershoot
  core::Twist t{v_.value(), w_.value()};
  core::WheelCommand wheels = wheels_from_twist(t, robot_);
  const core::WheelCommand sat = saturate_wheels(wheels, p_.max_wheel_rad_s);
  if (!(sat == wheels)) {
    // Only when v and w, limited separately, crossed the wheel limit on the
    // way to a reachable target; scaled here as a last resort.
    ++counters_.wheel_saturations;
    wheels = sat;
    t = twist_from_wheels(wheels, robot_);
    v_.override_value(t.linear_m_s, dt);
    w_.override_value(t.angular_rad_s, dt);
  }
  // Anti-windup input for the next step: the command did not follow the law.
  saturated_v_ = bent_v_ || std::abs(t.linear_m_s - c.v) > 0.05 * p_.max_linear_m_s;
  saturated_w_ = bent_w_ || std::abs(t.angular_rad_s - c.w) > 0.05 * p_.max_angular_rad_s;
  bent_v_ = false;
  bent_w_ = false;
  if (!finite(t) || !std::isfinite(wheels.left_rad_s) || !std::isfinite(wheels.right_rad_s)) {
    // Never reached in a correct build; the wheels must not see it anyway.
    ++counters_.internal_faults;
    v_.reset();
    w_.reset();
    reset_follow_state();
    t = {};
    wheels = {};
    out.stop_reason = StopReason::kInternalFault;
  }
  out.twist = t;
  out.wheels = wheels;
  out.emergency = c.emergency || c.emergency_linear;
}

std::optional<double> Controller::candidate_bearing(core::Timestamp now) const noexcept {
  if (!measurement_ || measurement_->state != core::TargetState::kLost || !measurement_->has_candidate ||
      core::to_seconds(now - measurement_->capture_stamp) > p_.stale_timeout_s)
    return std::nullopt;
  return std::atan(camera_.normalize(measurement_->candidate).x);  // positive right
}

bool Controller::fresh_tracking(core::Timestamp now) const noexcept {
  return measurement_ && measurement_->state == core::TargetState::kTracking &&
         core::to_seconds(now - measurement_->capture_stamp) <= p_.stale_timeout_s;
}

StepOutput Controller::step(const StepInput& in) noexcept {
  ++counters_.steps;
  StepOutput out;
  const double dt = step_dt(in.now);
  accept_inputs(in);
  {
    // Odometry and the sonars' looks for obstacle passing's clear space.
    const core::Twist moved = feedback_ ? *feedback_ : core::Twist{v_.value(), w_.value()};
    avoid_.move(moved.linear_m_s, moved.angular_rad_s, dt);  // the odometry the trail is in too
    for (std::size_t i = 0; i < ranges_.size(); ++i)
      if (ranges_[i]) avoid_.look(i, mount(i), ranges_[i]->valid, ranges_[i]->range_m, ranges_[i]->stamp);
    std::array<Echo, 8> echoes{};
    avoid_.mark({echoes.data(), fresh_echoes(echoes)}, in.now);
  }

  out.obstacle_inside = obstacle_inside_stop_distance(in.now);
  out.path_clear = path_clear(in.now);
  if (out.obstacle_inside && !protective_latched_) {
    protective_latched_ = true;
    ++counters_.protective_stops;
  }
  track_latch_echoes(in.now);
  out.moved_off = moved_off(in.now);
  if (in.intent != Intent::kSearch) {
    search_start_.reset();
    search_round_ = false;
    trail_phase_ = TrailPhase::kNone;
    trail_s_ = 0.0;
  }

  Command cmd;  // zero unless a law below sets it
  const bool was_following = following_;
  following_ = false;
  bool latched_follow = false;
  if (in.intent == Intent::kEStop) {
    out.stop_reason = StopReason::kEStop;
    cmd.immediate = true;
  } else if (protective_latched_ && in.intent == Intent::kFollow && fresh_tracking(in.now)) {
    // The stop distance is about motion toward the obstacle (see the search
    // below): v brakes at the emergency rate and stays at zero, the law's
    // turn in place keeps the target in view. Fully stopped, the robot
    // watched the target walk out of the image at a corner (the corner
    // scenario, 17.3-18.8 s: a wall inside the stop distance, the person
    // walking off to the right, the box left on the wall).
    cmd = servo_law(in, dt, out);
    cmd.v = 0.0;
    cmd.emergency_linear = true;
    if (out.stop_reason == StopReason::kNone) avoid(cmd, true, true, dt, out);  // turn away from the obstacle
    out.stop_reason = StopReason::kProtectiveStop;
    latched_follow = true;
  } else if (protective_latched_ && in.intent != Intent::kSearch) {
    out.stop_reason = StopReason::kProtectiveStop;
    cmd.emergency = true;
  } else if (in.intent == Intent::kStop) {
    out.stop_reason = StopReason::kGuiderStop;
  } else if (in.intent == Intent::kSearch) {
    if (!search_start_) search_start_ = in.now;
    if (core::to_seconds(in.now - *search_start_) > p_.search_timeout_s + trail_s_) {
      out.stop_reason = StopReason::kSearchTimeout;
    } else {
      // Along her trail first (no candidate or aim: they are image points
      // of where the robot stood, and she is ahead on the trail), then the turn.
      const bool on_trail = trail_drive(in.search_side, protective_latched_, cmd, dt, out);
      if (on_trail) {
        // cmd: the drive's (or the turn to face her way).
      } else if (const std::optional<double> bearing = candidate_bearing(in.now)) {
        // A candidate is being confirmed: face it (the law's proportional
        // gain on its bearing, no faster than the search turn) instead of
        // sweeping on. The fixed turn carried the returning person across
        // and out of the image before the re-detector's passes were done;
        // turning with the scene also moves the gate with it (ego-motion).
        // In place: nothing drives toward a candidate that is not the target yet.
        if (std::abs(*bearing) >= p_.deadband_bearing_rad)
          cmd.w = std::clamp(-p_.gain_p * *bearing, -p_.search_rate_rad_s, p_.search_rate_rad_s);
      } else {
        // Left is counter-clockwise (w > 0). Unknown side: where the target was last seen.
        core::Side side = in.search_side;
        if (side == core::Side::kUnknown) {
          side = last_bearing_rad_ > 0.0 ? core::Side::kRight : core::Side::kLeft;
        }
        cmd.w = side == core::Side::kLeft ? p_.search_rate_rad_s : -p_.search_rate_rad_s;
      }
      out.mode = Mode::kSearching;
      // Toward the side the turn goes (the candidate's or aim's, else the search side).
      int drive_side = cmd.w > 0.0 ? 1 : -1;
      if (cmd.w == 0.0) drive_side = in.search_side == core::Side::kLeft ? 1 : -1;
      if (!on_trail) search_drive(drive_side, protective_latched_, cmd, dt, out);
      // The stop distance is about motion toward the obstacle: a turn in
      // place does not approach it, so a protective stop keeps v at zero
      // (braked at the emergency rate) and lets the search turn. Otherwise a
      // robot that stopped near a wall could never search (the human long
      // walk ended so at 176.7 s: a wall 0.47 m ahead, search timeout).
      if (protective_latched_) {
        out.stop_reason = StopReason::kProtectiveStop;
        cmd.emergency_linear = true;
      }
    }
  } else if (!measurement_) {
    out.stop_reason = StopReason::kNoMeasurement;
  } else if (measurement_->state != core::TargetState::kTracking) {
    out.stop_reason = StopReason::kTargetLost;
  } else if (core::to_seconds(in.now - measurement_->capture_stamp) > p_.stale_timeout_s) {
    out.stop_reason = StopReason::kStaleMeasurement;
    cmd.emergency = true;
  } else {
    if (!was_following) {
      // (Re-)acquisition: fresh integrator (but for a held linear part) and
      // depth; the limiter continues from the measured speed, so following
      // resumes without a jump.
      reset_follow_state();
      restore_held_integral(in.now);
      if (feedback_) {
        v_.reset(feedback_->linear_m_s);
        w_.reset(feedback_->angular_rad_s);
      }
    }
    following_ = true;
    cmd = servo_law(in, dt, out);
    if (out.stop_reason != StopReason::kNone) following_ = false;
    if (following_) avoid(cmd, false, true, dt, out);
  }
  if (following_) {
    held_since_.reset();
  } else {
    // Loss or stop: the law's state starts empty next time, but for the
    // linear integral held (frozen, unused) from the moment following
    // stopped; an e-stop drops it too.
    if (was_following) {
      held_integral_v_ = integral_(0);
      held_since_ = in.now;
    }
    if (in.intent == Intent::kEStop) held_since_.reset();
    reset_follow_state();
  }
  // Passing belongs to one follow, or to one search's drive.
  if (!following_ && !latched_follow && !search_round_ && !out.trail_driving) avoid_.reset();

  shape(cmd, dt, out);
  out.protective_stop_latched = protective_latched_;
  out.search_extension_s = trail_s_;
  out.counters = counters_;
  return out;
}

}  // namespace followd::servo
