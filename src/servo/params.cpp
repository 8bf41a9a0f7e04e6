// SPDX-License-Identifier: Apache-2.0
#include "servo/params.hpp"

namespace followd::servo {

void describe(core::FieldVisitor& f, ServoParams& p) {
  f.real("follow_distance_m", p.follow_distance_m, {0.5, 10.0}, "m", "desired distance to the person");
  f.real("follow_band_m", p.follow_band_m, {0.0, 5.0}, "m", "tolerated distance error (paper: 0.5)");
  f.real("person_height_m", p.person_height_m, {0.5, 2.5}, "m",
         "assumed person height: desired box and depth Z = fy*H/h (method.md 3.2)");
  f.real("person_width_m", p.person_width_m, {0.1, 1.5}, "m",
         "assumed person width: desired box and depth at close range");
  f.real("deadband_distance_m", p.deadband_distance_m, {0.0, 1.0}, "m",
         "depth error treated as zero (dead band)");
  f.real("deadband_bearing_rad", p.deadband_bearing_rad, {0.0, 0.2}, "rad",
         "bearing error treated as zero (dead band)");
  f.real("gain_p", p.gain_p, {0.0, 20.0}, "1/s", "proportional gain k1 (eq. 35)");
  f.real("gain_i", p.gain_i, {0.0, 20.0}, "1/s^2", "integral gain k2 (eq. 35)");
  f.real("integral_converging_fraction", p.integral_converging_fraction, {0.0, 1.0}, "1",
         "anti-windup: integrate an axis only while its error shrinks slower than this * its speed");
  f.real("braking_fraction", p.braking_fraction, {0.05, 1.0}, "1",
         "proportional approach speed <= sqrt(2 * this * decel * depth error)");
  f.real("integral_max_fraction", p.integral_max_fraction, {0.0, 1.0}, "1",
         "anti-windup: |k2*integral| at most this fraction of the speed limits");
  f.real("integral_hold_s", p.integral_hold_s, {0.0, 10.0}, "s",
         "the linear integral (the person's speed) is held frozen this long after following stops and "
         "restored when following resumes within it with no echo inside the stop distance at that speed "
         "(0: never)");
  f.real("singular_value_min", p.singular_value_min, {1e-12, 1.0}, "1",
         "pseudo-inverse singular-value threshold (eq. 33)");
  f.real("condition_max", p.condition_max, {1.0, 1e12}, "1",
         "interaction-matrix condition number above which the servo stops");
  f.real("depth_min_m", p.depth_min_m, {0.05, 5.0}, "m", "depth estimate lower bound");
  f.real("depth_max_m", p.depth_max_m, {1.0, 100.0}, "m", "depth estimate upper bound");
  f.real("depth_filter_s", p.depth_filter_s, {0.0, 5.0}, "s", "depth low-pass time constant");
  f.real("range_fresh_s", p.range_fresh_s, {0.0, 2.0}, "s", "ultrasonic readings older than this are unused");
  f.real("range_consistency", p.range_consistency, {0.0, 1.0}, "1",
         "ultrasonic gives the depth when within this fraction of the box-height depth");
  f.real("person_half_depth_m", p.person_half_depth_m, {0.0, 1.0}, "m",
         "the person's centre behind the surface the ultrasonic echo comes from: range + this is the "
         "depth (the box depth and follow_distance_m mean the centre)");
  f.real("range_max_m", p.range_max_m, {0.5, 50.0}, "m", "readings beyond this are absurd and ignored");
  f.real("max_linear_m_s", p.max_linear_m_s, {0.0, 5.0}, "m/s", "forward speed limit");
  f.real("max_angular_rad_s", p.max_angular_rad_s, {0.0, 10.0}, "rad/s", "yaw rate limit");
  f.real("max_linear_accel_m_s2", p.max_linear_accel_m_s2, {0.01, 20.0}, "m/s^2", "speed-up limit");
  f.real("max_linear_decel_m_s2", p.max_linear_decel_m_s2, {0.01, 20.0}, "m/s^2", "slow-down limit");
  f.real("max_linear_jerk_m_s3", p.max_linear_jerk_m_s3, {0.01, 500.0}, "m/s^3", "jerk limit");
  f.real("max_angular_accel_rad_s2", p.max_angular_accel_rad_s2, {0.01, 50.0}, "rad/s^2",
         "yaw acceleration limit");
  f.real("max_angular_jerk_rad_s3", p.max_angular_jerk_rad_s3, {0.01, 1000.0}, "rad/s^3", "yaw jerk limit");
  f.real("emergency_decel_m_s2", p.emergency_decel_m_s2, {0.01, 50.0}, "m/s^2",
         "deceleration of fault stops (stale, obstacle); also the obstacle stop distance");
  f.real("emergency_angular_decel_rad_s2", p.emergency_angular_decel_rad_s2, {0.01, 100.0}, "rad/s^2",
         "yaw deceleration of fault stops");
  f.real("max_wheel_rad_s", p.max_wheel_rad_s, {0.1, 500.0}, "rad/s",
         "wheel speed limit; both wheels scale together (eq. 28, curvature kept)");
  f.boolean("allow_reverse", p.allow_reverse, "allow negative forward speed");
  f.real("rotate_in_place_bearing_rad", p.rotate_in_place_bearing_rad, {0.0, 1.6}, "rad",
         "bearing error above which the robot only turns");
  f.real("border_margin_px", p.border_margin_px, {0.0, 50.0}, "px",
         "box this close to the top/bottom border is cut off: close-range mode");
  f.real("stale_timeout_s", p.stale_timeout_s, {0.01, 10.0}, "s", "older measurement: brake to zero");
  f.real("obstacle_latency_s", p.obstacle_latency_s, {0.0, 2.0}, "s",
         "latency in the stop distance v*latency + v^2/(2*a_dec) + margin");
  f.real("obstacle_margin_m", p.obstacle_margin_m, {0.0, 5.0}, "m", "margin in the stop distance");
  f.real(
      "moved_off_m", p.moved_off_m, {0.0, 2.0}, "m",
      "a latched protective stop's obstacle has walked off when every sensor that saw an echo in the "
      "path (as far as a stop from max_linear_m_s needs) since the latch now reads a valid echo at least "
      "this much farther than the nearest it saw (a missing echo is no evidence): the guider then releases "
      "the stop as soon as the path is clear, without guider.protective_resume_clear_s (a passer-by "
      "measured walking on, crossing); 0: never");
  f.real("body_half_width_m", p.body_half_width_m, {0.05, 2.0}, "m",
         "half the robot's width plus a side margin: an ultrasonic echo this close to the centre line ahead "
         "is in the path");
  f.real("search_rate_rad_s", p.search_rate_rad_s, {0.0, 3.0}, "rad/s",
         "active search turn rate (method.md 2.1)");
  f.real(
      "avoid_distance_m", p.avoid_distance_m, {0.0, 4.0}, "m",
      "obstacle passing: a side sonar echo nearer than this is near (turn away from it when blocked, no turn "
      "back toward it while passing); 0: off (no approach cap, no turn away, no passing)");
  f.real("avoid_creep_m_s", p.avoid_creep_m_s, {0.0, 1.0}, "m/s",
         "obstacle passing: the forward speed is capped so the robot comes to rest before the stop distance "
         "of an echo that "
         "can lie in its path; a cap below this blocks the robot, which then turns in place away from the "
         "blocking "
         "side");
  f.real("avoid_turn_rad_s", p.avoid_turn_rad_s, {0.0, 3.0}, "rad/s",
         "obstacle passing: turn-away rate in place");
  f.real("avoid_max_target_bearing_rad", p.avoid_max_target_bearing_rad, {0.0, 1.6}, "rad",
         "obstacle passing: the turn away's limit on the target's bearing when no box is known (the search's "
         "drive); with a box, the limit is where the box reaches the image's edge (camera model, the box's "
         "half width)");
  f.real(
      "avoid_range_noise_m", p.avoid_range_noise_m, {0.0, 0.5}, "m",
      "obstacle passing: the approach cap's room to the stop distance is shortened by this (sonar noise), so "
      "creeping does not flicker the protective stop");
  f.real(
      "avoid_memory_s", p.avoid_memory_s, {0.0, 6.0}, "s",
      "obstacle passing: at a creep (up to 1.5 x avoid_creep_m_s) the protective stop and the approach cap "
      "leave out the points of a sonar echo's arc that another look (another sensor, or the same at another "
      "heading, in odometry) found clear within this time: a side echo at the beam's inner edge is not taken "
      "as "
      "in the path when the robot's turn showed it is not there; 0: off");
  f.real(
      "avoid_unmark_look_s", p.avoid_unmark_look_s, {0.05, 6.0}, "s",
      "obstacle passing: a side echo's arc edge leaving the beams is remembered (marked) unless a look of "
      "the "
      "last this long (at most avoid_memory_s) found its place clear; older looks were taken from elsewhere "
      "and "
      "the odometry's drift since moves their cones off what they saw (corner seed 3 with the trail drive: "
      "0.488 m past the kiosk's corner at 6 s, 0.536 m at 1 s, but the long walk stopped at lap 1's kiosk at "
      "1 s); much shorter keeps a passer-by's echo edges marked (crossing seed 2 at 0.2 s: 93.2 % in band "
      "against 100 %)");
  f.real("avoid_pass_m", p.avoid_pass_m, {0.0, 10.0}, "m",
         "obstacle passing: after a turn away the law does not turn back toward that side (and creeps at "
         "avoid_creep_m_s where it would only turn) until the robot has travelled this far with that side's "
         "sonars seeing nothing nearer than avoid_distance_m and no remembered edge of a passing-side echo's "
         "arc lies within berth / sin(outermost beam angle) of the robot (beside the body no beam sees)");
  f.real("avoid_turn_back_braking", p.avoid_turn_back_braking, {0.0, 1.0}, "1",
         "obstacle passing: the turn back to the target after a turn away (during the pass and after its "
         "release, until her bearing is within avoid_turn_back_done_rad) is capped so the robot can still "
         "brake to her bearing at this fraction of max_angular_accel_rad_s2: the law's turn far off-axis "
         "swung the robot past her; 0: off");
  f.real("avoid_turn_back_done_rad", p.avoid_turn_back_done_rad, {0.0, 0.5}, "rad",
         "obstacle passing: the turn back (avoid_turn_back_braking) ends once the target's bearing is within "
         "this");
  f.real("search_drive_m_s", p.search_drive_m_s, {0.0, 1.0}, "m/s",
         "active search round an obstacle: when the front sonar or one on the search side has an echo within "
         "avoid_distance_m (the person went out of view behind an obstacle), the search drives at this speed "
         "turning toward the search side, bent by the obstacle passing rules (round the obstacle, under the "
         "stop distance), instead of only turning in place (0.4 drives round the corner scenario's kiosk); "
         "0: off");
  f.real("search_drive_max_m", p.search_drive_max_m, {0.0, 20.0}, "m",
         "active search round an obstacle: the drive ends after this travel, the search turns in place on");
  f.real(
      "trail_speed_m_s", p.trail_speed_m_s, {0.0, 1.0}, "m/s",
      "the target's trail: after a loss the search first drives along her trail (her positions in odometry "
      "from bearing and depth while following) at up to this speed to where she was last seen, with the "
      "protective stop and obstacle passing in force, faces the way she went and searches from there; 0: off "
      "(the search turns in place where she was lost)");
  f.real("trail_spacing_m", p.trail_spacing_m, {0.05, 2.0}, "m",
         "the target's trail: points are kept this far apart (64 points, the oldest overwritten)");
  f.real("trail_lookahead_m", p.trail_lookahead_m, {0.1, 5.0}, "m",
         "the target's trail: the drive steers for the first trail point at least this far from the robot");
  f.real("trail_standoff_m", p.trail_standoff_m, {0.0, 5.0}, "m",
         "the target's trail: the drive ends this near the trail's end (where she was last seen)");
  f.real(
      "trail_peak_ratio", p.trail_peak_ratio, {0.0, 1.0}, "1",
      "the target's trail: a frame is a trail point only when its tracking peak is at least this fraction of "
      "the running mean of the recorded frames' peaks (not the box sliding onto what hides her)");
  f.real("trail_max_s", p.trail_max_s, {0.0, 60.0}, "s",
         "the target's trail: the drive and the turn to face her way last at most this long; the search's "
         "time-out is extended by the time they took");
  f.real("trail_stall_s", p.trail_stall_s, {0.1, 30.0}, "s",
         "the target's trail: the drive gives up (the search turns in place from there) when the way left "
         "along the trail has not shrunk by 0.1 m for this long");
  f.real("trail_max_age_s", p.trail_max_age_s, {0.0, 30.0}, "s",
         "the target's trail: only a trail whose end was seen at most this long before the search starts is "
         "driven; older trails are forgotten when a new follow starts");
  f.check(p.avoid_turn_rad_s <= p.max_angular_rad_s, "avoid_turn_rad_s", "must not exceed max_angular_rad_s");
  f.check(p.depth_min_m < p.depth_max_m, "depth_min_m", "must be below depth_max_m");
  f.check(p.search_rate_rad_s <= p.max_angular_rad_s, "search_rate_rad_s",
          "must not exceed max_angular_rad_s");
}

}  // namespace followd::servo
