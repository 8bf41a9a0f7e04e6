// SPDX-License-Identifier: Apache-2.0
#pragma once
// Visual-servo parameters (method.md section 3, paper section V). Defaults
// live here only; `describe` gives every key its range, unit and meaning.
#include <vector>

#include "core/fields.hpp"

namespace followd::servo {

/// One ultrasonic sensor's mounting, robot frame (x ahead of the wheel axis, y left).
struct RangeMount {
  double forward_m = 0.0;
  double left_m = 0.0;
  double yaw_rad = 0.0;         ///< CCW from straight ahead
  double half_cone_rad = 0.26;  ///< half the beam width (HC-SR04: 15 deg)
};

struct ServoParams {
  // --- Target and desired box (method.md 3.3) ---
  /// Desired camera-to-person depth; sets the desired box s* (method.md 3.3, paper: 2 m).
  double follow_distance_m = 2.0;
  double follow_band_m = 0.5;            ///< tolerated distance error (paper: +-0.5 m)
  double person_height_m = 1.7;          ///< assumed person height H: desired box and depth Z = fy*H/h
  double person_width_m = 0.5;           ///< assumed person width: desired box and close-range depth
  double deadband_distance_m = 0.03;     ///< |depth error| below this counts as on target
  double deadband_bearing_rad = 0.0015;  ///< |bearing| below this counts as centred (~0.8 px)

  // --- PI law (eq. 35) ---
  double gain_p = 3.0;  ///< k1 [1/s]
  double gain_i = 2.5;  ///< k2 [1/s^2]
  /// Conditional integration: an axis integrates only while its error shrinks
  /// slower than this fraction of the robot's own speed on that axis (so the
  /// person's own motion opposes it). Approaching a standing person builds no
  /// windup, and without reverse a windup overshoot could not be undone.
  double integral_converging_fraction = 0.5;
  /// The proportional approach speed is capped so the robot can still stop at
  /// the goal: v_p <= sqrt(2 * braking_fraction * decel * depth error).
  double braking_fraction = 0.5;
  double integral_max_fraction = 1.0;  ///< |k2 * integral| <= this * speed limit (anti-windup)
  /// The linear integral is the law's estimate of the person's own speed. When
  /// the law stops running (target lost, a protective or guider stop) it is
  /// held, frozen and unused, this long, and restored if following resumes
  /// within it and no echo lies inside the stop distance at that speed;
  /// otherwise following starts from an empty integral. 0: always empty.
  double integral_hold_s = 1.5;
  double singular_value_min = 1e-4;  ///< pseudo-inverse drops singular values below this
  double condition_max = 1e4;        ///< larger condition number: ill-posed, stop

  // --- Depth (method.md 3.2) ---
  double depth_min_m = 0.3;
  double depth_max_m = 15.0;
  double depth_filter_s = 0.03;     ///< first-order filter time constant on Z
  double range_fresh_s = 0.2;       ///< ultrasonic reading older than this is not used
  double range_consistency = 0.25;  ///< ultrasonic used for Z when |range-Z_box| <= this * Z_box
  double range_max_m = 8.0;         ///< readings above this (or negative) are absurd: ignored
  /// The ultrasonic echo comes from the person's near surface (back, legs),
  /// the box depth and follow_distance_m mean their centre: the range plus
  /// this is the depth. About half an adult's front-to-back depth with the
  /// legs' swing (the simulator's body is a cylinder of radius 0.22 m).
  double person_half_depth_m = 0.2;

  // --- Command shaping ---
  double max_linear_m_s = 1.5;     ///< |v| limit
  double max_angular_rad_s = 1.5;  ///< |w| limit
  double max_linear_accel_m_s2 = 1.0;
  double max_linear_decel_m_s2 = 1.5;
  double max_linear_jerk_m_s3 = 5.0;
  double max_angular_accel_rad_s2 = 3.0;
  double max_angular_jerk_rad_s3 = 20.0;
  double emergency_decel_m_s2 = 3.0;  ///< stops with a fault reason (stale, obstacle)
  double emergency_angular_decel_rad_s2 = 8.0;
  double max_wheel_rad_s = 20.0;  ///< both wheels scaled together above this (keeps curvature)
  bool allow_reverse = false;
  double rotate_in_place_bearing_rad = 0.45;  ///< |bearing| above this: v target 0

  // --- Close range ---
  double border_margin_px = 2.0;  ///< box within this of the top/bottom border counts as cut off

  // --- Safety in the loop ---
  // Not config keys of [servo]: the daemon sets them from the keys that own
  // them (app::servo_params): the fl-servo row's rate_hz, guider.search_timeout_s.
  double rate_hz = 100.0;           ///< nominal loop rate (first-step dt)
  double stale_timeout_s = 0.5;     ///< measurement older than this: brake
  double obstacle_latency_s = 0.1;  ///< sensing + actuation latency in the stop distance
  double obstacle_margin_m = 0.5;   ///< added to the stop distance
  /// A latched protective stop's obstacle walked off (StepOutput::moved_off)
  /// when every sensor that saw an echo in the path (as far as a full-speed
  /// stop needs) since the latch now reads a valid echo at least this much
  /// farther than the nearest it saw then: a measured range, where a missing
  /// echo is no evidence (a ping can miss a wall). 0: never reported.
  double moved_off_m = 0.15;
  double search_rate_rad_s = 0.5;  ///< active search turn rate (method.md 2.1)
  double search_timeout_s = 8.0;   ///< search time before stopping
  /// Where each ultrasonic sensor (RangeReading::sensor) sits and looks
  /// ([[range.sensors]]): the depth aid uses the ones looking ahead, the
  /// obstacle stop the echoes that can lie in the robot's path.
  std::vector<RangeMount> range_mounts{RangeMount{}};
  /// How much older than its stamp the range a reading reports is on an
  /// approaching obstacle: the reading is the median of the sensor's last
  /// median_samples pings, one refresh apart, stamped with the newest, so it
  /// is (median_samples - 1) / 2 refreshes behind. Set from [range]
  /// (app::servo_params); the stop distance adds it and each reading's age.
  double range_median_lag_s = 0.0;

  // --- Footprint ---
  double body_half_width_m = 0.35;  ///< half the robot's width plus a side margin: its path's half width

  // --- Obstacle passing (servo/obstacle_avoid.hpp) ---
  double avoid_distance_m = 1.0;              ///< a side echo nearer than this is "near"; 0: all rules off
  double avoid_creep_m_s = 0.2;               ///< approach cap below this: blocked (turn away); passing creep
  double avoid_range_noise_m = 0.03;          ///< the approach cap's room is shortened by this
  double avoid_turn_rad_s = 0.6;              ///< turn-away rate in place
  double avoid_max_target_bearing_rad = 0.4;  ///< turn-away limit with no box known (else the image edge)
  double avoid_memory_s = 6.0;                ///< ClearSpace: looks this recent exclude arc points (0: off)
  /// mark(): a look this recent (at most avoid_memory_s) that found the place
  /// clear keeps a side echo's arc edge from being remembered. 1 s keeps the
  /// corner of corner seed 3 (trail drive) at 0.536 m instead of 0.488 m
  /// (older looks, from elsewhere, are off by the odometry's drift since), but
  /// the long walk with the trail drive then stops at lap 1's kiosk (session
  /// 22: 15.1 % in band against 54.4 % at 6 s), so the default stays 6 s.
  double avoid_unmark_look_s = 6.0;
  double avoid_pass_m = 0.4;  ///< passing ends after this travel with nothing near on that side
  /// The turn back to the target after a turn away (during the pass and after
  /// its release, until her bearing is within avoid_turn_back_done_rad): the
  /// law's turn toward her is capped so the robot can still brake to her
  /// bearing at this fraction of max_angular_accel_rad_s2 (after the jerk's
  /// ramp), as its approach is capped to brake to the follow distance. The
  /// law's proportional turn there is far larger than its turn near the axis
  /// (pillar seed 2: 3.7 rad/s at 0.48 rad, the far box's height error read
  /// through the corners' y rows), saturated at max_angular_rad_s: the robot
  /// swung past her and lost her. 0: off (the law's turn as it is).
  double avoid_turn_back_braking = 0.5;
  double avoid_turn_back_done_rad = 0.05;  ///< the turn back ends once her bearing is within this
  /// Active search round an obstacle: when the front beam or a beam on the
  /// search side has an echo within avoid_distance_m (the person went out of
  /// view behind it), the search drives at this speed, turning toward the
  /// search side, bent by the passing rules (round the obstacle, under the
  /// stop distance) instead of only turning in place; 0: off (the default:
  /// on, pillar seed 2 came to a time-out after a short loss the turn in
  /// place recovers, and the kiosk's person, back in view, was not re-detected).
  double search_drive_m_s = 0.0;
  double search_drive_max_m = 4.0;  ///< the search's drive ends after this travel (then it turns in place)
  // --- The target's trail (servo/trail.hpp) ---
  /// After a loss, the search first drives along the target's trail (her
  /// positions in odometry while following) at up to this speed to where she
  /// was last seen, with the protective stop and obstacle passing in force,
  /// then faces the way she went and searches from there; 0: off (the search
  /// turns where the robot lost her). On since session 22, with the kiosk's
  /// two fixes (the re-acquirer's prediction does not hold the drive's start;
  /// the drive's own turn in place is not a stall): the long walk 54.4 % in
  /// band against 15.3 % off (round both laps' kiosks; STOPPED at lap 3's
  /// pillar), 0 collisions. Its closest pass: corner seed 3, 0.488 m moving
  /// past the kiosk's corner, 0.575 m at rest (see avoid_unmark_look_s).
  double trail_speed_m_s = 0.3;
  double trail_spacing_m = 0.25;   ///< trail points are kept this far apart (64 points)
  double trail_lookahead_m = 0.6;  ///< the drive steers for the first trail point at least this far
  double trail_standoff_m = 0.4;   ///< the drive ends this near the trail's end
  /// A frame is a trail point only when its tracking peak is at least this
  /// fraction of the running mean of the recorded frames' peaks: the box
  /// sliding onto the occluder as she goes behind it (corner seed 1,
  /// 16.7-19.0 s: peak 0.33-0.54 against ~0.75) is not where she walked.
  double trail_peak_ratio = 0.75;
  /// The drive (and the turn to face her way) lasts at most this long; the
  /// search's time-out is extended by the time it took.
  double trail_max_s = 12.0;
  /// The drive gives up (the search turns in place from there) when the way
  /// left along the trail has not shrunk by 0.1 m for this long (blocked).
  double trail_stall_s = 4.0;
  /// Only a trail whose end was seen at most this long before the search
  /// starts is driven (and older trails are forgotten at a new follow).
  double trail_max_age_s = 2.0;
};

void describe(core::FieldVisitor& f, ServoParams& p);

}  // namespace followd::servo
