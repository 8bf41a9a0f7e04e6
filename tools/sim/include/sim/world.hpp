// SPDX-License-Identifier: Apache-2.0
#pragma once
// The simulated world's geometry and motion: static obstacles as vertical
// segments, people walking their waypoints, and the geometric queries the
// simulator needs (ultrasonic ray casts, clearance, line-of-sight).
// Rendering lives in renderer.hpp; this file knows nothing about pixels.
#include <algorithm>
#include <cstddef>
#include <deque>
#include <optional>
#include <vector>

#include "sim/scenario.hpp"

namespace followd::sim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

/// A vertical face: the segment a -> b on the ground, from z0 to z1.
struct Segment {
  Vec2 a, b;
  double z0_m = 0.0;
  double z1_m = 1.0;
};

struct PersonState {
  Vec2 position;
  double heading_rad = 0.0;  ///< walking direction
  /// Where the body faces: the heading turned over PersonWalk::kTurn_s at a
  /// corner of the path (the walking direction itself turns at once).
  double facing_rad = 0.0;
  double walk_phase_rad = 0.0;  ///< gait phase (one cycle = two steps)
  double speed_m_s = 0.0;
  /// Stride amplitude, 0 (standing) to 1 (full stride): the speed's share of
  /// PersonWalk::kFullGait_m_s, ramped over PersonWalk::kGaitRamp_s at a
  /// start, a stop or a change of speed.
  double gait = 0.0;
  /// Share of the full sideways sway of the walk: all of it from a quarter
  /// stride (0.15 m/s) up, a third of it standing (weight shifts).
  [[nodiscard]] double sway_share() const noexcept { return 0.3 + 0.7 * std::min(1.0, 4.0 * gait); }
};

/// One person's walk as a timeline: position, heading and gait at any time.
class PersonWalk {
 public:
  static constexpr double kStride_m = 1.4;      ///< one gait cycle (two steps) of a walking adult
  static constexpr double kFullGait_m_s = 0.6;  ///< from this speed up the figure walks at full stride
  /// The stride grows from standing to the walk's (and shrinks at a stop) over this time, as
  /// people accelerate over 0.5-1 s: a stride that switched in one frame changed the figure's
  /// appearance at once (the tracker's peak fell 0.90 -> 0.48 at the end of quick's pause).
  static constexpr double kGaitRamp_s = 0.8;
  /// The body turns to a new heading over this time, centred on the corner: a figure turned by
  /// 90 degrees in one frame halved the tracker's peak (0.91 -> 0.46 at quick's turn, 21.5 s).
  static constexpr double kTurn_s = 0.8;
  explicit PersonWalk(const PersonSpec& spec);
  [[nodiscard]] PersonState at(double t_s) const;
  /// When the walk ends (infinity for laps = 0).
  [[nodiscard]] double end_s() const noexcept { return end_s_; }
  /// Length of the whole walk (one lap for laps = 0).
  [[nodiscard]] double length_m() const noexcept { return length_m_; }

 private:
  /// Position, heading, phase and speed at t_s, without the gait.
  [[nodiscard]] PersonState path_at(double t_s) const;

  struct Leg {
    double t0 = 0.0, t1 = 0.0;  ///< seconds from the start of the lap
    Vec2 from, to;
    double dist0 = 0.0;  ///< distance walked before this leg (in the lap)
    double heading = 0.0;
  };
  std::vector<Leg> legs_;  ///< legs of one lap, pauses as zero-length legs
  double start_s_ = 0.0;
  double lap_s_ = 0.0;
  double lap_m_ = 0.0;
  int laps_ = 1;
  double end_s_ = 0.0;
  double length_m_ = 0.0;
};

class World {
 public:
  static constexpr double kPersonRadius_m = 0.22;  ///< body as a cylinder, for ray casts
  /// Local avoidance (avoid_robot): a walking person keeps this much free
  /// space between their body and the robot's footprint...
  static constexpr double kAvoidMargin_m = 0.3;
  /// ...reacting to a robot up to this far ahead on their way...
  static constexpr double kAvoidLookahead_m = 2.5;
  /// ...and steps back onto their path at this speed once it is clear.
  static constexpr double kRejoin_m_s = 0.25;

  explicit World(Scenario scenario);

  [[nodiscard]] const Scenario& scenario() const noexcept { return scenario_; }
  [[nodiscard]] const std::vector<Segment>& segments() const noexcept { return segments_; }
  [[nodiscard]] std::size_t person_count() const noexcept { return walks_.size(); }
  [[nodiscard]] std::size_t target_index() const noexcept { return target_; }
  [[nodiscard]] const PersonWalk& walk(std::size_t i) const { return walks_[i]; }
  /// Person i at time t: their walk plus the sidestep avoid_robot() has
  /// built up before t (kept for the last seconds; earlier times get the
  /// oldest kept sidestep).
  [[nodiscard]] PersonState person(std::size_t i, double t_s) const;

  /// Local avoidance of the robot, called once per simulated tick with the
  /// robot's position at `t_s`; acts on person() for times after `t_s`.
  /// Pedestrians sidestep a robot in their way: a walking person with the
  /// robot's footprint ahead (within kAvoidLookahead_m along their heading,
  /// and within body radii + kAvoidMargin_m of their line) steps sideways,
  /// away from it, at up to their walking speed, and rejoins their path when
  /// it is clear. What they cannot avoid still collides: a standing person
  /// does not move, nobody reacts to a robot behind them (one driving into
  /// a person's back hits them), and the sidestep is no faster than the walk
  /// (a robot driving at someone faster than they can step aside hits them). They do not step
  /// into walls (the other side, or no sidestep).
  void avoid_robot(double t_s, Vec2 robot_xy);
  /// A run that begins at scenario time `t_s` (RunOptions::start_s): the
  /// first avoid_robot() step counts from there, not from 0.
  void start_avoiding_at(double t_s) { last_avoid_s_ = t_s; }
  /// Simulated time the scenario runs for.
  [[nodiscard]] double duration_s() const noexcept { return duration_s_; }

  /// Distance along the horizontal ray from `origin` at height `z_m` to the
  /// first obstacle or person, or nullopt beyond `max_m`.
  [[nodiscard]] std::optional<double> ray_cast(Vec2 origin, double yaw_rad, double z_m, double max_m,
                                               double t_s) const;
  /// Shortest distance from `p` to an obstacle surface.
  [[nodiscard]] double obstacle_clearance_m(Vec2 p) const;
  /// Shortest distance from `p` to a person's body surface.
  [[nodiscard]] double people_clearance_m(Vec2 p, double t_s) const;
  /// Whether the straight line from `eye` to `point` is free of obstacles and
  /// of people other than `self`.
  [[nodiscard]] bool line_of_sight(const Vec3& eye, const Vec3& point, std::size_t self, double t_s) const;
  /// Brightness factor at time t for a camera at `where` (events x shade).
  [[nodiscard]] double lighting_gain(double t_s, Vec2 where) const;

 private:
  Scenario scenario_;
  std::vector<Segment> segments_;
  std::vector<PersonWalk> walks_;
  struct Sidestep {
    double from_s = 0.0;  ///< applies to times after this
    Vec2 offset;
  };
  std::vector<std::deque<Sidestep>> sidesteps_;  ///< per person, oldest first, never empty
  double last_avoid_s_ = 0.0;
  std::size_t target_ = 0;
  double duration_s_ = 0.0;
};

/// The four ground corners of a box (counter-clockwise).
[[nodiscard]] std::vector<Vec2> box_corners(const BoxSpec& b);

}  // namespace followd::sim
