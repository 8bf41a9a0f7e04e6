// SPDX-License-Identifier: Apache-2.0
#include "servo/obstacle_avoid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace followd::servo {
namespace {

/// -1 right, +1 left, 0 a beam that holds straight ahead (cannot tell the side).
int side_of(const RangeMount& m) noexcept {
  if (std::abs(m.yaw_rad) <= m.half_cone_rad) return 0;
  return m.yaw_rad > 0.0 ? 1 : -1;
}

/// path_ahead_m over the arc samples `keep(angle)` accepts.
template <class Keep>
std::optional<double> nearest_in_path(const RangeMount& m, double range_m, double half_width_m,
                                      const Keep& keep) noexcept {
  // The echo comes from somewhere on the arc of the beam at that range; the
  // samples that lie ahead within the path's half width of the centre line
  // are where it may be in the path (a turn in place does not approach
  // anything: a round footprint, so only the straight path counts).
  constexpr int kSamples = 9;
  std::optional<double> nearest;
  for (int k = 0; k < kSamples; ++k) {
    const double a = m.yaw_rad + m.half_cone_rad * (2.0 * k / (kSamples - 1) - 1.0);
    const double ahead = range_m * std::cos(a);
    const double lateral = m.left_m + range_m * std::sin(a);
    if (ahead >= 0.0 && std::abs(lateral) <= half_width_m && (!nearest || ahead < *nearest) && keep(a))
      nearest = ahead;
  }
  return nearest;
}

double wrap(double a) noexcept { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

std::optional<double> path_ahead_m(const RangeMount& m, double range_m, double half_width_m) noexcept {
  return nearest_in_path(m, range_m, half_width_m, [](double) { return true; });
}

void ClearSpace::move(double v_m_s, double w_rad_s, double dt_s) noexcept {
  pose_.advance(v_m_s, w_rad_s, dt_s);
}

void ClearSpace::add(const RangeMount& m, double clear_to_m, core::Timestamp stamp) noexcept {
  const core::PlanarPoint at = pose_.to_odometry(m.forward_m, m.left_m);
  looks_[next_] = {at.x_m, at.y_m, pose_.yaw_rad + m.yaw_rad, m.half_cone_rad, clear_to_m, stamp};
  next_ = (next_ + 1) % kLooks;
  count_ = std::min(count_ + 1, kLooks);
}

bool ClearSpace::cleared(const RangeMount& m, double range_m, double angle_rad, core::Timestamp now,
                         double memory_s, double tolerance_m) const noexcept {
  double x = 0.0, y = 0.0;
  point(m, range_m, angle_rad, x, y);
  return cleared_since(x, y, std::nullopt, now, memory_s, tolerance_m);
}

void ClearSpace::point(const RangeMount& m, double range_m, double angle_rad, double& x,
                       double& y) const noexcept {
  const core::PlanarPoint at = pose_.to_odometry(m.forward_m, m.left_m);
  x = at.x_m + range_m * std::cos(pose_.yaw_rad + angle_rad);
  y = at.y_m + range_m * std::sin(pose_.yaw_rad + angle_rad);
}

void ClearSpace::to_robot(double x, double y, double& ahead, double& left) const noexcept {
  const core::PlanarPoint r = pose_.to_robot({x, y});
  ahead = r.x_m;
  left = r.y_m;
}

bool ClearSpace::clears(const Look& l, double x, double y, double tolerance_m) noexcept {
  const double dx = x - l.x;
  const double dy = y - l.y;
  // Inside the look's beam (its outer 10 % left out: the sonar's cone is
  // not sharp) and nearer than what it found, by the tolerance.
  return std::abs(wrap(std::atan2(dy, dx) - l.axis)) <= 0.9 * l.half_cone &&
         std::hypot(dx, dy) < l.clear_to - tolerance_m;
}

bool ClearSpace::cleared_since(double x, double y, std::optional<core::Timestamp> since, core::Timestamp now,
                               double memory_s, double tolerance_m) const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    const Look& l = looks_[i];
    if ((since && !(l.stamp > *since)) || core::to_seconds(now - l.stamp) > memory_s) continue;
    if (clears(l, x, y, tolerance_m)) return true;
  }
  return false;
}

bool ClearSpace::newest_clears(double x, double y, double tolerance_m) const noexcept {
  return count_ > 0 && clears(looks_[(next_ + kLooks - 1) % kLooks], x, y, tolerance_m);
}

void ObstacleAvoid::mark(std::span<const Echo> echoes, core::Timestamp now) noexcept {
  if (!(p_.avoid_distance_m > 0.0)) return;
  constexpr int kSamples = 9;
  for (const Echo& e : echoes) {
    const int side = side_of(e.mount);
    if (side == 0 || e.range_m > p_.avoid_distance_m) continue;
    // The arc's two edge samples only: what goes out of a beam's sight (the
    // robot turning or driving) leaves it through an edge, so the last look
    // that held it had it there (the outer 10 % of a cone no look of that
    // sonar ever clears); what lies inside the cone stays in its sight. Every
    // sample held a wide obstacle's free side as "maybe there" (the search's
    // drive round a kiosk: beside the robot at 0.44 m, never re-looked).
    for (int k = 0; k < kSamples; k += kSamples - 1) {
      const double a = e.mount.yaw_rad + e.mount.half_cone_rad * (2.0 * k / (kSamples - 1) - 1.0);
      // Where another look found it clear lately, the echo did not come
      // from there: looks of the last avoid_unmark_look_s (default 6 s, the
      // clear space's whole memory). An older look was taken from
      // elsewhere, and the odometry's drift since moves its cone off what it
      // saw. Corner seed 3 (trail drive): the front beam's looks 4.6-6 s old,
      // from 0.4-1 m back on the approach, had seen the kiosk's corner; with
      // ~4 deg and 0.1 m of drift since, they "cleared" the right beam's
      // outer edge on the corner for the whole turn that took it out of the
      // beam, the marks stayed 0.14-0.2 m short of it, and the drive passed
      // it at 0.488 m (1 s: 0.536 m, but the long walk stopped at lap 1's
      // kiosk: see the param). Not only the freshest looks
      // (range_fresh_s, 0.2 s: 0.540 m): a passer-by's echo edges then stay
      // marked where the looks before it came had seen clear, and hold the
      // follow (crossing seed 2: 93.2 % in band against 100 %).
      if (p_.avoid_memory_s > 0.0 &&
          clear_.cleared(e.mount, e.range_m, a, now, std::min(p_.avoid_unmark_look_s, p_.avoid_memory_s),
                         p_.avoid_range_noise_m))
        continue;
      Mark m;
      clear_.point(e.mount, e.range_m, a, m.x, m.y);
      m.side = side;
      m.stamp = now;
      // The same reading comes every step: keep one mark per cm (the
      // newest mark lies up to that beyond the edge the robot turned to).
      bool known = false;
      for (std::size_t i = 0; i < marks_count_ && !known; ++i) {
        const double dx = marks_[i].x - m.x, dy = marks_[i].y - m.y;
        if (dx * dx + dy * dy < 0.01 * 0.01) {
          marks_[i].stamp = now;
          known = true;
        }
      }
      if (known) continue;
      // Full: the oldest gives way (marks_next_ turns round the full array).
      if (marks_count_ < kMarks) {
        marks_[marks_count_++] = m;
      } else {
        marks_[marks_next_] = m;
        marks_next_ = (marks_next_ + 1) % kMarks;
      }
    }
  }
}

double ObstacleAvoid::edge_rad() const noexcept {
  double edge = 0.0;
  for (const RangeMount& m : p_.range_mounts) edge = std::max(edge, std::abs(m.yaw_rad) + m.half_cone_rad);
  return edge;
}

bool ObstacleAvoid::marked_near() const noexcept {
  // Beyond berth / sin(edge) an unseen point (outside every beam, |angle| >
  // edge) stays outside the berth on a straight drive after any turn.
  const double edge = edge_rad();
  const double berth = std::max(p_.body_half_width_m, p_.obstacle_margin_m);
  const double reach = edge > 0.0 && edge < 0.5 * std::numbers::pi ? berth / std::sin(edge) : berth;
  for (std::size_t i = 0; i < marks_count_; ++i) {
    if (marks_[i].side == pass_side_ && !(marks_[i].stamp < pass_since_) &&
        clear_.distance_to(marks_[i].x, marks_[i].y) < reach)
      return true;
  }
  return false;
}

std::optional<double> ObstacleAvoid::unseen_ahead_m(double berth, int side) const noexcept {
  std::optional<double> nearest;
  for (std::size_t i = 0; i < marks_count_; ++i) {
    const Mark& mk = marks_[i];
    double ahead = 0.0, left = 0.0;
    clear_.to_robot(mk.x, mk.y, ahead, left);
    const int on = left > 0.0 ? 1 : left < 0.0 ? -1 : mk.side;
    if (on != side || !(ahead > 0.0) || std::abs(left) > berth || (nearest && ahead >= *nearest)) continue;
    // Outside a pass only a mark in the blind wedge counts (beyond every
    // beam's outer edge, 55 deg: no beam can show it again without a turn
    // toward it). The gaps between the beams (15-25 deg) and their fringes
    // are left to the pass as before: counting marks there outside a pass
    // capped v for a second at the long walk's start (a left echo at
    // 0.83-1.0 m), the walk diverged and its pillar was never re-found
    // (10.0 % in band against 15.4 %). In a pass the passing side's marks
    // made since it started count wherever no beam holds them.
    const bool this_pass = pass_side_ != 0 && mk.side == pass_side_ && !(mk.stamp < pass_since_);
    if (!this_pass && std::abs(std::atan2(left, ahead)) <= edge_rad()) continue;
    // Inside a beam (its edge included: marks are made there) the live echo
    // stands for it (rule 1 proper).
    const bool seen = std::any_of(p_.range_mounts.begin(), p_.range_mounts.end(), [&](const RangeMount& m) {
      return std::abs(wrap(std::atan2(left - m.left_m, ahead - m.forward_m) - m.yaw_rad)) <=
             m.half_cone_rad + 1e-6;
    });
    if (!seen) nearest = ahead;
  }
  return nearest;
}

void ObstacleAvoid::look(std::size_t sensor, const RangeMount& m, bool valid, double range_m,
                         core::Timestamp stamp) noexcept {
  if (sensor >= last_look_.size() || stamp == last_look_[sensor]) return;
  last_look_[sensor] = stamp;
  // No echo: clear as far as anything here cares (avoid_distance_m).
  clear_.add(m, valid ? range_m : p_.avoid_distance_m, stamp);
  // A remembered point this look found clear was not where the echo came
  // from: it is forgotten now, not when the look has left the clear space's
  // ring (at 100 looks a second the ring holds 1.3 s; a mark cleared while
  // the robot drove on came back once its looks were gone). One farther
  // than avoid_distance_m is forgotten too: from there no drive outside
  // every beam brings it into the berth without a turn toward it that shows it.
  const bool clearing = p_.avoid_memory_s > 0.0;
  for (std::size_t i = 0; i < marks_count_;) {
    if ((clearing && clear_.newest_clears(marks_[i].x, marks_[i].y, p_.avoid_range_noise_m)) ||
        clear_.distance_to(marks_[i].x, marks_[i].y) > p_.avoid_distance_m) {
      marks_[i] = marks_[--marks_count_];
      marks_next_ = 0;
    } else {
      ++i;
    }
  }
}

double ObstacleAvoid::never_cleared_within_m(double speed_m_s) const noexcept {
  const double v = std::max(0.0, speed_m_s);
  const double lat = p_.obstacle_latency_s + p_.range_fresh_s + p_.range_median_lag_s;
  return p_.obstacle_margin_m + p_.avoid_range_noise_m + v * lat + v * v / (2.0 * p_.emergency_decel_m_s2);
}

std::optional<double> ObstacleAvoid::remembered_ahead_m(const RangeMount& m, double range_m,
                                                        double half_width_m, double speed_m_s,
                                                        core::Timestamp now) const noexcept {
  // An echo nearer than the margin plus the robot's stopping travel is never
  // explained away: the robot is not to come nearer than the margin, whatever
  // the other looks say. With the margin alone (the stopping distance at
  // rest) a creep went on to a 0.53 m reading, latched there and rolled on
  // to rest 0.47-0.49 m from the obstacle (corner's kiosk in the search's
  // drive, kiosk15; the long walk's pillar from 170 s at 185.9 s, 0.493 m).
  if (range_m < never_cleared_within_m(speed_m_s)) return path_ahead_m(m, range_m, half_width_m);
  return nearest_in_path(m, range_m, half_width_m, [&](double a) {
    return !clear_.cleared(m, range_m, a, now, p_.avoid_memory_s, p_.avoid_range_noise_m);
  });
}

bool ObstacleAvoid::echo_in_path(const RangeMount& m, double range_m, double stop_m, double speed_m_s,
                                 core::Timestamp now) const noexcept {
  const bool remember = p_.avoid_distance_m > 0.0 && creeping(speed_m_s);
  const std::optional<double> ahead =
      remember ? remembered_ahead_m(m, range_m, p_.body_half_width_m, speed_m_s, now)
               : path_ahead_m(m, range_m, p_.body_half_width_m);
  return ahead && *ahead < stop_m;
}

double ObstacleAvoid::approach_cap(double ahead_m) const noexcept {
  // The room is shortened by the readings' noise, so a cap that keeps the
  // robot creeping does not flicker the stop on and off.
  const double room = ahead_m - p_.obstacle_margin_m - p_.avoid_range_noise_m;
  if (!(room > 0.0)) return 0.0;
  // Brake to rest within the room at braking_fraction of the normal rate ...
  const double braking = std::sqrt(2.0 * p_.braking_fraction * p_.max_linear_decel_m_s2 * room);
  // ... and keep the stop distance (v latency + v^2 / (2 a_emergency)) inside
  // 80 % of the room, so the cap itself never latches the stop. The latency
  // is the stop's at its worst: the loop's, the oldest reading it uses
  // (range_fresh_s) and the median's lag.
  const double a = p_.emergency_decel_m_s2;
  const double lat = p_.obstacle_latency_s + p_.range_fresh_s + p_.range_median_lag_s;
  const double inside = a * (-lat + std::sqrt(lat * lat + 2.0 * 0.8 * room / a));
  return std::min(braking, inside);
}

double ObstacleAvoid::turn_away_rate(int side, const AvoidInput& in) const noexcept {
  // The law's proportional servo on the target's bearing, its set point moved
  // from the centre to the limit on the obstacle's side: full rate while far
  // from it, slowing into it (no overshoot: the turn's braking, the frame's
  // latency), negative (back toward the target) beyond it. A flat rate up to
  // the limit carried a centred person 0.15 rad past it, to the image's edge.
  // The limit is where the target's box reaches the image's edge on that
  // side: a fixed 0.4 rad held the robot still at a pillar (pillar seed 2,
  // a 40 px box at 5 m: whole in view up to 0.59 rad; clear of the pillar at
  // 0.56) that a little more turn would have cleared.
  const double target_toward_side = side * -in.bearing_rad;  // > 0: the target lies on that side
  const std::optional<double>& in_view = side > 0 ? in.in_view_left_rad : in.in_view_right_rad;
  const double limit = in_view ? *in_view : p_.avoid_max_target_bearing_rad;
  const double rate = p_.gain_p * (limit - target_toward_side);
  return std::clamp(rate, -p_.avoid_turn_rad_s, p_.avoid_turn_rad_s);
}

int ObstacleAvoid::near_side(std::span<const Echo> echoes) const noexcept {
  bool left = false;
  bool right = false;
  for (const Echo& e : echoes) {
    if (e.range_m > p_.avoid_distance_m) continue;
    const int s = side_of(e.mount);
    left = left || s > 0;
    right = right || s < 0;
  }
  if (left == right) return 0;
  return left ? 1 : -1;
}

bool ObstacleAvoid::hides_toward(std::span<const Echo> echoes, int side) const noexcept {
  if (!(p_.avoid_distance_m > 0.0)) return false;
  return std::any_of(echoes.begin(), echoes.end(), [&](const Echo& e) {
    const int s = side_of(e.mount);
    return e.range_m <= p_.avoid_distance_m && (s == 0 || s == side);
  });
}

AvoidCommand ObstacleAvoid::step(const AvoidInput& in) noexcept {
  AvoidCommand out;
  out.v_m_s = in.v_m_s;
  out.w_rad_s = in.w_rad_s;
  if (!(p_.avoid_distance_m > 0.0)) return out;

  // Rule 1: the approach cap, and which sides the echoes that block lie on.
  bool front_blocks = false;
  bool left_blocks = false;
  bool right_blocks = false;
  const bool memory = creeping(in.speed_m_s);
  // The passing berth: what lies within the margin of the centre line ahead
  // is driven round, not only what the stop's path holds, so the robot
  // passes (and comes to rest beside) an obstacle no nearer than the margin
  // (pillar, avoid12: beside it at 0.41-0.44 m).
  const double berth = std::max(p_.body_half_width_m, p_.obstacle_margin_m);
  for (const Echo& e : in.echoes) {
    const std::optional<double> ahead = path_ahead_m(e.mount, e.range_m, berth);
    if (!ahead) continue;
    double cap = approach_cap(*ahead);
    if (memory && cap < p_.avoid_creep_m_s) {
      // Where the other looks leave it, the echo may be out of the path: go
      // on at a creep at most (the remembered clear space is trusted at a
      // creep only).
      const std::optional<double> left = remembered_ahead_m(e.mount, e.range_m, berth, in.speed_m_s, in.now);
      cap = left ? approach_cap(*left) : INFINITY;
      cap = std::min(cap, p_.avoid_creep_m_s);
    }
    out.speed_cap_m_s = std::min(out.speed_cap_m_s, cap);
    if (cap >= p_.avoid_creep_m_s) continue;
    const int s = side_of(e.mount);
    front_blocks = front_blocks || s == 0;
    left_blocks = left_blocks || s > 0;
    right_blocks = right_blocks || s < 0;
  }
  // The berth holds for what went out of every beam too: a mark (a side
  // echo's remembered arc edge) beside the body, ahead of the axis and within
  // the berth of the line, is driven round like the echo it was. The beams
  // see nothing there; without it the pass's creep drove straight along a
  // line 0.48 m from the pillar it had turned away from (the long walk,
  // 180.8-182.0 s: from 0.552 to 0.496 m, at rest there 4 s), and, with the
  // marks kept only during a pass, a drive that turned toward a corner it had
  // seen before the pass ended passed it at 0.48 m (corner seed 2, trail drive).
  for (const int s : {1, -1}) {
    if (const std::optional<double> unseen = unseen_ahead_m(berth, s)) {
      const double cap = approach_cap(*unseen);
      out.speed_cap_m_s = std::min(out.speed_cap_m_s, cap);
      if (cap < p_.avoid_creep_m_s) (s > 0 ? left_blocks : right_blocks) = true;
    }
  }
  if (out.v_m_s > out.speed_cap_m_s) {
    out.v_m_s = out.speed_cap_m_s;
    out.bent = true;
  }

  // Rule 2: blocked on one side: turn in place away from it while the target
  // stays in view (its bearing moves toward the obstacle's side as we turn).
  int side = 0;
  if (left_blocks != right_blocks) {
    side = left_blocks ? 1 : -1;
    if (front_blocks && near_side(in.echoes) != side) side = 0;
  } else if (front_blocks && !left_blocks) {
    side = near_side(in.echoes);
  }
  const bool blocked = front_blocks || left_blocks || right_blocks;
  if (blocked && side != 0) {
    out.turn_away_from = side;
    if (side != pass_side_) pass_since_ = in.now;
    pass_side_ = side;
    turning_back_ = true;
    pass_clear_m_ = 0.0;
    out.v_m_s = 0.0;
    out.w_rad_s = -side * turn_away_rate(side, in);
    out.bent = true;
    return out;
  }

  // Rule 3: passing. No turn back toward the obstacle's side while that
  // side still sees something near, and for avoid_pass_m of travel after.
  if (pass_side_ != 0) {
    bool near = false;
    for (const Echo& e : in.echoes)
      near = near || (side_of(e.mount) == pass_side_ && e.range_m <= p_.avoid_distance_m);
    // Counted in distance travelled: standing still passes nothing.
    pass_clear_m_ = near ? 0.0 : pass_clear_m_ + std::max(0.0, in.speed_m_s) * in.dt_s;
    // Not seen is not passed: what was seen may now be beside the body, in
    // no beam (pillar seed 1: released there, turned back and driven at it).
    if (pass_clear_m_ >= p_.avoid_pass_m && !in.latched && !marked_near()) {
      pass_side_ = 0;
    } else {
      out.passing_side = pass_side_;
      if (out.w_rad_s * pass_side_ > 0.0) {
        out.w_rad_s = 0.0;
        out.bent = true;
        // The law's turn in place (the target far off-axis) would now hold the
        // robot still beside the obstacle: creep on past it instead (capped).
        if (!in.latched && out.v_m_s < p_.avoid_creep_m_s &&
            std::abs(in.bearing_rad) >= 0.7 * p_.rotate_in_place_bearing_rad)
          out.v_m_s = std::min(out.speed_cap_m_s, p_.avoid_creep_m_s);
      }
    }
  }
  brake_turn_back(in, out);
  return out;
}

void ObstacleAvoid::brake_turn_back(const AvoidInput& in, AvoidCommand& out) noexcept {
  // Only with a bearing to brake to, i.e. with a limit on it: her box's in
  // the follow, or the trail drive's goal (Controller::avoid's
  // goal_limit_rad); not the search's drive round an obstacle (bearing 0).
  if (!turning_back_ || !in.in_view_left_rad || !(p_.avoid_turn_back_braking > 0.0)) return;
  if (std::abs(in.bearing_rad) <= p_.avoid_turn_back_done_rad) {
    turning_back_ = false;
    return;
  }
  // After the pass the target is far off-axis (the turn away took her to the
  // image's edge), where the law's turn is several times its near-axis gain
  // (the corners' y rows read the far box's height error as turn) and
  // saturates; braking from there at the angular limit took the robot past
  // her (pillar seed 2, 25.1-26.4 s: 1.45 rad/s, her box from x 568 to 19 of
  // 640 and lost). As the approach is capped to brake to the follow
  // distance: what it can still stop in, after the jerk's ramp.
  if (out.w_rad_s * -in.bearing_rad <= 0.0) return;  // not turning toward her
  const double accel = p_.max_angular_accel_rad_s2;
  const double ramp_s = accel / p_.max_angular_jerk_rad_s3;
  const double room = std::max(0.0, std::abs(in.bearing_rad) - std::abs(in.turn_rate_rad_s) * ramp_s);
  const double cap = std::sqrt(2.0 * p_.avoid_turn_back_braking * accel * room);
  if (std::abs(out.w_rad_s) > cap) {
    out.w_rad_s = std::copysign(cap, out.w_rad_s);
    out.bent = true;
  }
}

}  // namespace followd::servo
