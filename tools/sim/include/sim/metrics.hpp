// SPDX-License-Identifier: Apache-2.0
#pragma once
// The run's metrics: ground truth (where the people and the robot really
// are, what the camera really shows) against what the guider concluded.
// The runner feeds it every servo tick (distance, clearance, motion) and
// every frame whose vision output reached the servo (boxes, visibility);
// json() is the metrics JSON `followd sim --json` writes (keys: README
// "Simulator"). Separate from the loop so tests can drive it with scripted
// inputs and see each count move.
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/geometry.hpp"
#include "guider/vision_worker.hpp"
#include "sim/world.hpp"

namespace followd::sim {

// Ground-truth thresholds (documented in the README's Simulator section).
inline constexpr double kOnTargetIou = 0.3;      ///< tracking box counts as the target
inline constexpr double kOffTargetIou = 0.1;     ///< below this it is not the target
inline constexpr double kInView = 0.3;           ///< visible body fraction counted as "in view"
inline constexpr double kOutOfView = 0.15;       ///< below this an out-of-view event starts
inline constexpr double kBackInView = 0.5;       ///< above this the person is back
inline constexpr double kReturnWindow_s = 5.0;   ///< goal: comebacks within 5 s must be recovered
inline constexpr double kRecoverWindow_s = 5.0;  ///< after coming back, tracking on target within this
inline constexpr double kCollision_m = 0.3;      ///< clearance from the robot centre under this = contact
inline constexpr double kRest_m_s = 0.02;        ///< body speed under this counts as standing still,
inline constexpr double kRest_rad_s = 0.05;      ///< with the turn rate under this

class Metrics {
 public:
  /// `image_w_px` x `image_h_px`: the camera image, to tell a true box that
  /// is whole from one clipped at the border (the scale error is only scored
  /// on whole ones).
  /// `start_s`: the scenario time the run begins at (RunOptions::start_s).
  Metrics(double follow_m, double band_m, int image_w_px = 640, int image_h_px = 480, double start_s = 0.0)
      : follow_m_(follow_m),
        band_m_(band_m),
        image_w_(image_w_px),
        image_h_(image_h_px),
        start_s_(start_s),
        moving_until_(start_s) {}

  /// One servo tick: the robot's pose, camera and target positions, the
  /// clearances to obstacles and people, the body speed; `dt` since the last.
  void tick(const Pose2& robot, Vec2 camera, Vec2 target, double obstacle_clear, double people_clear,
            double body_speed, double dt);

  /// One camera frame (at its capture time): the target's and the others'
  /// true boxes (clipped to the image) and the target's visible fraction
  /// against the guider's output.
  void frame(double t, const guider::VisionOutput& v, const std::optional<core::Box>& target_box,
             const std::vector<std::optional<core::Box>>& other_boxes, double visibility);

  /// The robot's body speeds at the end and how long it has been at rest
  /// (neither driving nor turning).
  void still(double t, double linear_m_s, double angular_rad_s);

  /// The run's figures, ended at scenario time `end_s` after `wall_s` of
  /// wall time (sim_seconds: end_s - the start).
  [[nodiscard]] nlohmann::json json(double end_s, double wall_s) const;

  [[nodiscard]] int lost_events() const noexcept { return lost_events_; }

 private:
  [[nodiscard]] bool whole_in_image(const core::Box& b) const;

  struct OutOfViewEvent {
    double start_s = 0.0;
    double back_s = -1.0;       ///< when visible again (-1: never)
    double recovered_s = -1.0;  ///< when tracked on target again after back_s (-1: not)
  };
  double follow_m_, band_m_;
  int image_w_, image_h_;
  double start_s_;
  double moving_until_;
  /// Guider box height / true box height, one per FOLLOW frame tracking on
  /// the target whose true box lies whole inside the image (the tracker's
  /// scale error; the servo's depth Z = fy*H/h is off by its inverse).
  std::vector<double> height_ratios_;
  std::vector<double> distances_;
  std::size_t ticks_ = 0, in_band_ = 0;
  std::size_t frames_ = 0, in_view_frames_ = 0, tracking_frames_ = 0, on_target_frames_ = 0;
  std::size_t off_target_frames_ = 0, distractor_frames_ = 0;
  int lost_events_ = 0, recovered_events_ = 0, collisions_ = 0, collisions_at_rest_ = 0;
  bool prev_tracking_ = false, awaiting_recovery_ = false, in_contact_ = false, out_of_view_ = false;
  std::vector<OutOfViewEvent> events_;
  std::map<std::string, std::size_t> state_frames_;
  double final_speed_ = 0.0, final_turn_ = 0.0, min_visibility_ = 1.0;
  double min_obstacle_ = std::numeric_limits<double>::infinity();
  double min_people_ = std::numeric_limits<double>::infinity();
  double peak_accel_ = 0.0, peak_jerk_ = 0.0, path_m_ = 0.0;
  Pose2 prev_;
  double prev_speed_ = 0.0, prev_accel_ = 0.0;
  bool have_prev_ = false, have_accel_ = false;
};

}  // namespace followd::sim
