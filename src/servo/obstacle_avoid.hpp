// SPDX-License-Identifier: Apache-2.0
#pragma once
// Driving round an obstacle instead of standing at it (issue 8).
//
// The protective stop (Controller) stays the hard limit: nothing here makes
// the robot faster or lets it nearer than the stop distance. Three rules bend
// the follow law's command, all from the same in-path geometry the stop uses
// (path_ahead_m):
//  1. Approach cap: v is capped so the robot comes to rest before the stop
//     distance of an echo that can lie in its path, braking at the normal
//     rate, instead of driving on at the law's speed and stopping at the
//     emergency rate deep inside it (pillar: latched at 0.69 m at 0.73 m/s,
//     rolled to 0.39 m).
//  2. Turn away: when that leaves the robot blocked (capped to a creep, or the
//     stop latched) by echoes on one side only, it turns in place away from
//     that side, as far as the target stays in view, until the path is clear:
//     the law's servo on the target's bearing with its set point where the
//     target's box reaches the image's edge on the obstacle's side (so it
//     slows into the limit and turns back toward a target beyond it).
//     A front echo (its beam holds straight ahead, so it cannot tell the side)
//     takes the side of a side sensor that sees something within
//     avoid_distance_m on one side only.
//  3. Pass: after a turn away the law may not turn back toward that side while
//     that side's sensors still see something within avoid_distance_m (and
//     for avoid_pass_m of travel after): the robot drives past the obstacle
//     first, creeping when the law would only turn. "No echo" is not "passed":
//     the beams cover -55..55 deg, an obstacle beside the body is seen by none,
//     so the pass also lasts while a point where a passing-side echo may have
//     gone out of sight (a mark, below) lies within berth / sin(edge) of the
//     robot (edge: the beams' outermost angle, 55 deg: 0.61 m). Past that a
//     turn in place cannot bring it into the berth unseen: outside every beam
//     a straight drive keeps it more than the berth beside the line; inside
//     one it is seen.
//  Marks (the blind wedge): every side echo within avoid_distance_m leaves,
//  in odometry, the points where what made it may go out of the beam's
//  sight: its arc's two edges, every step while it is the sensor's newest
//  reading (so up to the sensor's next look: the edges sweep with the robot).
//  They are made always, not only in a pass, and not forgotten when a pass or
//  a follow ends (they are places, not a pass's state): a corner that left
//  the side beam while the robot turned away, then swung back toward the
//  line while the robot turned toward it outside every beam, was passed at
//  0.48 m (corner seed 2 with the trail drive). A mark ahead of the axis and
//  within the berth of the line is driven round like an echo there (rule
//  1's cap, rule 2 away from its side) when no beam holds it and either it
//  lies beyond every beam's outer edge (|angle| > 55 deg, the blind wedge)
//  or it is the passing side's, made since the pass started; outside a pass
//  the gaps between the beams are not counted (see unseen_ahead_m). A look
//  that finds a mark's place clear forgets it; so does moving farther than
//  avoid_distance_m.
//  4. Turn back: from a turn away (through the pass and after its release)
//     until the target's bearing is within avoid_turn_back_done_rad, the
//     law's turn toward her is capped so the robot can brake to her bearing
//     (avoid_turn_back_braking). She is far off-axis there, where the law's
//     turn is several times its near-axis gain and saturates: it swung the
//     robot past her and lost her (pillar seed 2).
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>

#include "core/planar_pose.hpp"
#include "core/time.hpp"
#include "servo/params.hpp"

namespace followd::servo {

/// Nearest distance ahead (from the sensor) of a point on the arc of the beam
/// of `m` at `range_m` that lies ahead and within `half_width_m` of the centre
/// line: where the echo may be in the straight path. None: nowhere in it.
[[nodiscard]] std::optional<double> path_ahead_m(const RangeMount& m, double range_m,
                                                 double half_width_m) noexcept;

/// Where the sonars looked lately and saw nothing (odometry frame). A beam
/// cannot tell where across its 30 deg an echo came from; a point of the arc
/// that another look (another sensor, or the same one at another heading)
/// found clear within avoid_memory_s is not where it came from. Used only at
/// creeping speed (a walker can step into a cleared place; at a creep the
/// stop is not what protects from that).
class ClearSpace {
 public:
  /// Moves the robot's odometry pose by (v, w) for dt.
  void move(double v_m_s, double w_rad_s, double dt_s) noexcept;
  /// A look of sensor `m` that found nothing nearer than `clear_to_m`.
  void add(const RangeMount& m, double clear_to_m, core::Timestamp stamp) noexcept;
  /// Whether the point `range_m` along `angle_rad` (robot frame, from the
  /// sensor mounted as `m`) lies inside a look no older than `memory_s` that
  /// found it clear (by `tolerance_m`).
  [[nodiscard]] bool cleared(const RangeMount& m, double range_m, double angle_rad, core::Timestamp now,
                             double memory_s, double tolerance_m) const noexcept;
  void reset() noexcept { *this = ClearSpace{}; }
  /// Odometry position of the point `range_m` along `angle_rad` from sensor `m`.
  void point(const RangeMount& m, double range_m, double angle_rad, double& x, double& y) const noexcept;
  /// Distance of the robot from the odometry point (x, y).
  [[nodiscard]] double distance_to(double x, double y) const noexcept { return pose_.distance_to({x, y}); }
  /// The odometry point (x, y) in the robot's frame: `ahead` of the axis, `left` of the centre line.
  void to_robot(double x, double y, double& ahead, double& left) const noexcept;
  /// Whether a look no older than `memory_s`, and newer than `since` when
  /// set, found the odometry point (x, y) clear (by `tolerance_m`).
  [[nodiscard]] bool cleared_since(double x, double y, std::optional<core::Timestamp> since,
                                   core::Timestamp now, double memory_s, double tolerance_m) const noexcept;
  /// Whether the newest look found the odometry point (x, y) clear (by `tolerance_m`).
  [[nodiscard]] bool newest_clears(double x, double y, double tolerance_m) const noexcept;
  /// The robot's odometry pose the looks are in.
  [[nodiscard]] const core::PlanarPose& pose() const noexcept { return pose_; }

 private:
  struct Look {
    double x = 0.0, y = 0.0, axis = 0.0, half_cone = 0.0, clear_to = 0.0;
    core::Timestamp stamp{};
  };
  [[nodiscard]] static bool clears(const Look& l, double x, double y, double tolerance_m) noexcept;
  static constexpr std::size_t kLooks = 128;  // 6.4 s of looks at the default 20 per second
  std::array<Look, kLooks> looks_{};
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  core::PlanarPose pose_;
};

/// One fresh echo as the avoidance sees it.
struct Echo {
  RangeMount mount{};
  double range_m = 0.0;
};

struct AvoidInput {
  std::span<const Echo> echoes;  ///< fresh, valid readings only
  double bearing_rad = 0.0;      ///< target bearing, positive right
  /// The target's bearing toward the left / right (positive) at which its box
  /// reaches that edge of the image (camera model, the box's half width).
  /// None: no box (the search's drive); avoid_max_target_bearing_rad then.
  std::optional<double> in_view_left_rad;
  std::optional<double> in_view_right_rad;
  double v_m_s = 0.0;    ///< the law's command this step
  double w_rad_s = 0.0;  ///< the law's command this step (positive left)
  bool latched = false;  ///< the protective stop holds
  core::Timestamp now{};
  double speed_m_s = 0.0;        ///< the robot's speed (measured, else commanded)
  double turn_rate_rad_s = 0.0;  ///< the robot's turn rate (measured, else commanded; positive left)
  double dt_s = 0.01;
};

struct AvoidCommand {
  double v_m_s = 0.0;
  double w_rad_s = 0.0;
  double speed_cap_m_s = INFINITY;  ///< rule 1's cap (infinite: no echo in the path)
  int turn_away_from = 0;           ///< rule 2 this step: +1 from the left, -1 from the right, 0 none
  int passing_side = 0;             ///< rule 3: the side the obstacle is passed on, 0 none
  /// The command was bent (rules 1-3 changed v or w).
  [[nodiscard]] bool active() const noexcept { return turn_away_from != 0 || passing_side != 0 || bent; }
  bool bent = false;
};

class ObstacleAvoid {
 public:
  explicit ObstacleAvoid(const ServoParams& p) noexcept : p_(p) {}

  /// Bends the follow law's command (in.v_m_s, in.w_rad_s). Real-time safe.
  [[nodiscard]] AvoidCommand step(const AvoidInput& in) noexcept;
  /// Whether an echo within avoid_distance_m comes from a beam ahead or on
  /// side `side` (+1 left, -1 right): something there can hide a person who
  /// went out of view that way.
  [[nodiscard]] bool hides_toward(std::span<const Echo> echoes, int side) const noexcept;
  /// Ends a pass (a new follow). The marks stay: they are places.
  void reset() noexcept {
    pass_side_ = 0;
    pass_clear_m_ = 0.0;
    turning_back_ = false;
  }
  /// Every step, before the stop test: the robot's motion since the last step
  /// and sensor `sensor`'s reading (valid or not) when it is a new one.
  void move(double v_m_s, double w_rad_s, double dt_s) noexcept { clear_.move(v_m_s, w_rad_s, dt_s); }
  /// The robot's odometry pose (moved by move(), never reset): what else
  /// remembers places in odometry (the target's trail) takes it from here.
  [[nodiscard]] const core::PlanarPose& pose() const noexcept { return clear_.pose(); }
  void look(std::size_t sensor, const RangeMount& m, bool valid, double range_m,
            core::Timestamp stamp) noexcept;
  /// Every step, after the looks: marks where the fresh side echoes within
  /// avoid_distance_m may go out of sight (their arcs' edges at the robot's
  /// pose now), whatever drives the robot (the follow, a search's turn).
  void mark(std::span<const Echo> echoes, core::Timestamp now) noexcept;
  /// The stop's test (echo_in_path), where at creeping speed `speed_m_s`
  /// the arc points found clear by other looks are left out.
  [[nodiscard]] bool echo_in_path(const RangeMount& m, double range_m, double stop_m, double speed_m_s,
                                  core::Timestamp now) const noexcept;

 private:
  /// path_ahead_m without the arc points found clear (ClearSpace).
  [[nodiscard]] std::optional<double> remembered_ahead_m(const RangeMount& m, double range_m,
                                                         double half_width_m, double speed_m_s,
                                                         core::Timestamp now) const noexcept;
  [[nodiscard]] bool creeping(double speed_m_s) const noexcept {
    return p_.avoid_memory_s > 0.0 && std::abs(speed_m_s) <= 1.5 * p_.avoid_creep_m_s;
  }
  /// Rule 1's cap for an echo whose in-path point is `ahead_m` ahead.
  [[nodiscard]] double approach_cap(double ahead_m) const noexcept;
  /// Rule 2's turn rate away from side `side` (+1 left): avoid_turn_rad_s
  /// until the target nears the limit on that side (where its box reaches
  /// the image's edge; avoid_max_target_bearing_rad when no box is known),
  /// negative (back toward it) beyond.
  [[nodiscard]] double turn_away_rate(int side, const AvoidInput& in) const noexcept;
  /// Rule 4: while turning back to the target after a turn away, caps the
  /// command's turn toward her so the robot can brake to her bearing.
  void brake_turn_back(const AvoidInput& in, AvoidCommand& out) noexcept;
  /// +1 / -1 when something within avoid_distance_m is seen by side sensors
  /// on the left / right only, else 0.
  [[nodiscard]] int near_side(std::span<const Echo> echoes) const noexcept;

  /// Whether a mark of the passing side lies within berth / sin(edge) of the robot.
  [[nodiscard]] bool marked_near() const noexcept;
  /// Rule 1 for what the beams no longer see: how far ahead the nearest mark
  /// lies that is outside every beam, ahead of the axis, within `berth` of
  /// the centre line and on side `side` of it (+1 left). None: no such mark.
  [[nodiscard]] std::optional<double> unseen_ahead_m(double berth, int side) const noexcept;
  /// The margin plus what the robot covers before it stops from `speed_m_s`
  /// (the stop's worst latency, the emergency rate): an echo nearer than
  /// this is never explained away by the remembered clear space.
  [[nodiscard]] double never_cleared_within_m(double speed_m_s) const noexcept;

  ServoParams p_;
  ClearSpace clear_;
  struct Mark {
    double x = 0.0, y = 0.0;
    int side = 0;  ///< the side of the sensor that saw it
    core::Timestamp stamp{};
  };
  // The marks within avoid_distance_m (1 m) of a wall 0.6 m beside the robot
  // span 1.6 m of it: 160 at 1 cm, 320 with a wall on each side (the
  // oldest overwritten beyond).
  static constexpr std::size_t kMarks = 320;
  std::array<Mark, kMarks> marks_{};
  std::size_t marks_next_ = 0;
  std::size_t marks_count_ = 0;
  std::array<core::Timestamp, 8> last_look_{};
  int pass_side_ = 0;
  core::Timestamp pass_since_{};  ///< when the pass (on pass_side_) started
  /// The beams' outermost angle (55 deg).
  [[nodiscard]] double edge_rad() const noexcept;
  double pass_clear_m_ = 0.0;  ///< travel since the passing side's sensors last saw something near
  bool turning_back_ =
      false;  ///< rule 4: from a turn away until her bearing is within avoid_turn_back_done_rad
};

}  // namespace followd::servo
