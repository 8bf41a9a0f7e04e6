// SPDX-License-Identifier: Apache-2.0
#pragma once
// The visual-servo controller (method.md 3, paper section V): from the latest
// target measurement to wheel commands, with limits and safety in the loop.
//
// Usage (the servo thread, at a fixed rate, default 100 Hz):
//
//   servo::Controller ctl(cfg.servo, cfg.camera, cfg.robot);   // start-up
//   ...
//   servo::StepInput in;
//   in.now = core::MonotonicClock::now();
//   in.measurement = latest_measurement;        // std::optional, may be stale
//   in.ranges = {readings.data(), readings.size()};  // latest ultrasonic readings
//   in.drive_feedback = measured_twist;         // optional
//   in.intent = servo::Intent::kFollow;         // from the guider
//   const servo::StepOutput out = ctl.step(in);
//   drive.write(out.wheels);                    // always finite
//   if (out.stop_reason != servo::StopReason::kNone) log(servo::to_string(out.stop_reason));
//
// step() is real-time safe: no allocation, no exceptions, no locks, no I/O.
// The controller is not thread-safe: one thread owns it (and calls
// clear_protective_stop()/reset() from that thread, e.g. via a command mailbox).
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "core/camera_model.hpp"
#include "core/geometry.hpp"
#include "core/message.hpp"
#include "core/time.hpp"
#include "servo/camera.hpp"
#include "servo/interaction.hpp"
#include "servo/limiter.hpp"
#include "servo/obstacle_avoid.hpp"
#include "servo/params.hpp"
#include "servo/trail.hpp"

namespace followd::servo {

/// What the guider wants this step.
enum class Intent : std::uint8_t {
  kFollow,  ///< servo on the measurement
  kSearch,  ///< target lost: turn in place toward `search_side`, or face the measurement's
            ///< candidate while it is confirmed (bounded rate and time)
  kStop,    ///< come to rest at the normal deceleration
  kEStop,   ///< zero wheels now, no ramp
};

/// Why the command is (going to) zero. kNone: moving or holding under control.
enum class StopReason : std::uint8_t {
  kNone,
  kEStop,             ///< intent kEStop
  kGuiderStop,        ///< intent kStop
  kProtectiveStop,    ///< obstacle inside the stop distance; latched until clear_protective_stop()
                      ///< (blocks motion toward it; a search turn in place goes on)
  kNoMeasurement,     ///< following but no valid measurement was ever received
  kStaleMeasurement,  ///< measurement older than stale_timeout_s
  kTargetLost,        ///< following but the measurement says lost / none
  kSearchTimeout,     ///< search ran out of time
  kIllConditioned,    ///< interaction matrix rank-deficient or condition too large
  kInternalFault,     ///< a non-finite command was produced (never sent)
};
[[nodiscard]] std::string_view to_string(StopReason r) noexcept;

/// Which law produced the command.
enum class Mode : std::uint8_t { kStopped, kFollowing, kCloseRange, kRotateInPlace, kSearching };
[[nodiscard]] std::string_view to_string(Mode m) noexcept;

/// Where the depth used this step came from.
enum class DepthSource : std::uint8_t { kNone, kBoxHeight, kBoxWidth, kUltrasonic };
[[nodiscard]] std::string_view to_string(DepthSource s) noexcept;

struct StepInput {
  core::Timestamp now{};                         ///< this step's time (dt from consecutive calls)
  std::optional<core::Measurement> measurement;  ///< the latest one; may repeat, be stale or absent
  std::span<const core::RangeReading> ranges;    ///< latest reading of each ultrasonic sensor
  std::optional<core::Twist> drive_feedback;     ///< measured body twist (encoders)
  /// Robot twist since the measurement's capture (odometry/IMU): the corners
  /// are predicted forward by the measurement's age (latency compensation).
  std::optional<core::Twist> ego_motion;
  Intent intent = Intent::kStop;
  core::Side search_side = core::Side::kUnknown;  ///< for kSearch (re-detector's side)
};

struct TrackingErrors {
  std::array<double, 8> feature_error{};  ///< e = s - s* (eq. 34), normalised, x1 y1 .. x4 y4
  double depth_m = 0.0;                   ///< filtered target depth Z
  double distance_error_m = 0.0;          ///< Z - follow_distance_m
  double bearing_rad = 0.0;               ///< atan of the box centre's x, positive right
  double center_error_px = 0.0;           ///< box centre x minus principal point
  DepthSource depth_source = DepthSource::kNone;
  double condition = 0.0;               ///< of the interaction matrix used
  double integral_linear_m_s = 0.0;     ///< integral part of v (k2 * integral, eq. 35)
  double integral_angular_rad_s = 0.0;  ///< integral part of w
};

struct Counters {
  std::uint64_t steps = 0;
  std::uint64_t ignored_measurements = 0;  ///< non-finite / absurd box or stamp
  std::uint64_t ignored_ranges = 0;        ///< non-finite / negative / beyond range_max_m
  std::uint64_t ignored_feedback = 0;      ///< non-finite / absurd twist
  std::uint64_t clock_faults = 0;          ///< now not increasing, or a gap > 10 periods
  std::uint64_t ill_conditioned = 0;
  std::uint64_t protective_stops = 0;  ///< latches
  std::uint64_t internal_faults = 0;
  std::uint64_t wheel_saturations = 0;  ///< output scaled after the rate limiters
};

struct StepOutput {
  core::Twist twist{};          ///< the command (after limits and wheel saturation)
  core::WheelCommand wheels{};  ///< eq. 28 of `twist`; always finite
  StopReason stop_reason = StopReason::kNone;
  Mode mode = Mode::kStopped;
  bool emergency = false;  ///< this step braked at the emergency rate
  bool protective_stop_latched = false;
  bool obstacle_inside = false;  ///< an obstacle is inside the stop distance this step (latched or not)
  /// Every sensor has a fresh reading and no echo lies in the path within the
  /// stop distance from full speed: whatever latched the stop has moved off
  /// (a passer-by), not merely fallen outside the shorter stop distance of a
  /// robot that braked in front of it.
  bool path_clear = false;
  /// The protective stop is latched and every sensor that saw an echo in
  /// the path (as path_clear counts it) since it latched now reads a valid
  /// echo at least moved_off_m farther than the nearest it saw: what latched
  /// it was measured walking off (a passer-by), not lost by a missed ping.
  bool moved_off = false;
  TrackingErrors errors{};
  AvoidCommand avoidance{};  ///< how obstacle passing bent the follow law's command this step
  /// This search has driven along the target's trail (or turned to face her
  /// way at its end) this long: its time-out is extended by as much (the
  /// guider's too, through the servo report). 0 outside a search.
  double search_extension_s = 0.0;
  bool trail_driving = false;  ///< the search drives along (or faces the way of) the target's trail this step
  Counters counters{};
};

/// Whether an echo at `range_m` from a sensor mounted as `m` can lie in the
/// robot's straight path within `stop_m` ahead of the sensor: some point of
/// the beam's arc at that range is ahead, nearer than `stop_m`, and within
/// `half_width_m` of the centre line.
[[nodiscard]] bool echo_in_path(const RangeMount& m, double range_m, double stop_m,
                                double half_width_m) noexcept;

class Controller {
 public:
  Controller(const ServoParams& servo, const core::CameraParams& camera,
             const core::RobotParams& robot) noexcept;

  /// One control period. Real-time safe.
  [[nodiscard]] StepOutput step(const StepInput& in) noexcept;
  /// Clears a latched obstacle stop (an explicit operator command). The next
  /// step re-latches if the obstacle is still inside the stop distance.
  void clear_protective_stop() noexcept {
    protective_latched_ = false;
    latch_nearest_m_.fill(INFINITY);
  }
  /// Back to the start-up state (zero command, filters and integrator empty,
  /// latch cleared, counters kept).
  void reset() noexcept;

  [[nodiscard]] const ServoParams& params() const noexcept { return p_; }
  /// The loop period this controller is tuned for (1 / rate_hz): the servo
  /// thread must step it at this period.
  [[nodiscard]] core::Duration period() const noexcept { return core::from_seconds(1.0 / p_.rate_hz); }
  /// The desired box s* (normalised corners) and the box in pixels.
  [[nodiscard]] const Corners& desired_corners() const noexcept { return desired_; }

 private:
  struct Command {
    double v = 0.0;
    double w = 0.0;
    bool emergency = false;         ///< both axes brake at the emergency rates
    bool emergency_linear = false;  ///< only v brakes at the emergency rate (a turn in place goes on)
    bool immediate = false;         ///< e-stop: no ramp at all
  };
  [[nodiscard]] double step_dt(core::Timestamp now) noexcept;
  void accept_inputs(const StepInput& in) noexcept;
  /// v * (latency + reading r's age at `now` + the median's lag) + braking at
  /// the emergency rate + margin, at forward speed v.
  [[nodiscard]] double stop_distance(double v, const core::RangeReading& r,
                                     core::Timestamp now) const noexcept;
  [[nodiscard]] bool obstacle_inside_stop_distance(core::Timestamp now) const noexcept;
  /// Whether an echo lies in the path inside the stop distance at forward speed v.
  [[nodiscard]] bool obstacle_inside_stop_distance(double v, core::Timestamp now) const noexcept;
  /// See StepOutput::path_clear.
  [[nodiscard]] bool path_clear(core::Timestamp now) const noexcept;
  /// Sensor i's fresh reading, when it is a valid echo that can lie in the
  /// path within the full-speed stop distance (what keeps the path from clear).
  [[nodiscard]] const core::RangeReading* blocking_path(std::size_t i, core::Timestamp now) const noexcept;
  /// How many sensors are configured (at least the one straight ahead).
  [[nodiscard]] std::size_t configured_sensors() const noexcept;
  /// While the protective stop is latched, keeps each sensor's nearest
  /// in-path echo since it latched (cleared when it is not latched).
  void track_latch_echoes(core::Timestamp now) noexcept;
  /// See StepOutput::moved_off (from what track_latch_echoes kept).
  [[nodiscard]] bool moved_off(core::Timestamp now) const noexcept;
  /// Sensor i's reading, if it is no older than range_fresh_s at `now`.
  [[nodiscard]] const core::RangeReading* fresh_range(std::size_t i, core::Timestamp now) const noexcept;
  /// Sensor `sensor`'s mounting (straight ahead at the axis when not configured).
  [[nodiscard]] const RangeMount& mount(std::size_t sensor) const noexcept;
  [[nodiscard]] Command servo_law(const StepInput& in, double dt, StepOutput& out) noexcept;
  /// A tracking measurement no older than stale_timeout_s at `now`.
  [[nodiscard]] bool fresh_tracking(core::Timestamp now) const noexcept;
  /// The bearing (rad, positive right) of the re-detection candidate of a
  /// lost measurement no older than stale_timeout_s at `now`, if it has one.
  [[nodiscard]] std::optional<double> candidate_bearing(core::Timestamp now) const noexcept;
  [[nodiscard]] double estimate_depth(const Corners& c, bool close_range, core::Timestamp now, double dt,
                                      DepthSource& source) noexcept;
  void reset_follow_state() noexcept;
  /// At (re-)acquisition: the linear integral held since following stopped,
  /// if that was at most integral_hold_s ago and no echo lies inside the stop
  /// distance at the speed it stands for.
  void restore_held_integral(core::Timestamp now) noexcept;
  /// Obstacle passing (obstacle_avoid.hpp) on the follow law's command.
  /// `goal_limit_rad`: how far toward either side the turn away may carry
  /// the bearing (out.errors) when no box limits it (the trail's goal).
  void avoid(Command& c, bool latched, bool with_target, double dt, StepOutput& out,
             std::optional<double> goal_limit_rad = std::nullopt) noexcept;
  /// How far the target's bearing may go toward each side with its box
  /// (measurement_'s) whole in the image.
  void target_in_view_limits(AvoidInput& in) const noexcept;
  /// The fresh valid echoes as obstacle passing sees them; returns how many.
  std::size_t fresh_echoes(std::array<Echo, 8>& echoes) const noexcept;
  /// The active search's drive round an obstacle (search_drive_m_s) on the
  /// search turn `c` toward `side` (+1 left, -1 right).
  void search_drive(int side, bool latched, Command& c, double dt, StepOutput& out) noexcept;
  /// The target's trail while following: her position now from the law's
  /// bearing and depth (a new frame only).
  void record_trail(double depth_m, double x_normalized, const core::Measurement& m) noexcept;
  /// The search's drive along the target's trail to where she was last seen
  /// (trail_speed_m_s), then the turn to face the way she went. Sets `c` and
  /// returns true while it runs; false before it starts (the turn in place's
  /// first look toward `side`), once it is over, or when it never starts:
  /// the search turns as before.
  [[nodiscard]] bool trail_drive(core::Side side, bool latched, Command& c, double dt,
                                 StepOutput& out) noexcept;
  /// Whether the search's turn in place has had its first look toward `side`
  /// since the search started (trail_drive's wait).
  [[nodiscard]] bool first_look_done(core::Side side) const noexcept;
  void shape(const Command& c, double dt, StepOutput& out) noexcept;

  ServoParams p_;
  CameraModel camera_;
  core::RobotParams robot_;
  Corners desired_{};
  AxisLimits linear_limits_{};
  AxisLimits angular_limits_{};

  // State.
  std::optional<core::Timestamp> last_now_;
  std::optional<core::Measurement> measurement_;  ///< latest accepted one
  static constexpr std::size_t kMaxSensors = 8;
  std::array<std::optional<core::RangeReading>, kMaxSensors> ranges_{};
  std::optional<core::Twist> feedback_;
  AxisLimiter v_;
  AxisLimiter w_;
  Eigen::Vector2d integral_ = Eigen::Vector2d::Zero();  ///< of -J+ e, in (v, w) units * s
  double depth_m_ = 0.0;                                ///< filtered; 0 when unset
  // The linear integral when following last stopped, and since when (unset:
  // nothing held). Frozen: nothing integrates or applies it meanwhile.
  double held_integral_v_ = 0.0;
  std::optional<core::Timestamp> held_since_;
  bool following_ = false;  ///< last step ran the servo law (re-acquisition detection)
  bool rotating_in_place_ = false;
  bool saturated_v_ = false;
  bool saturated_w_ = false;
  bool bent_v_ = false;  ///< obstacle passing changed the law's v / w this step (no integration)
  bool bent_w_ = false;
  // Conditional integration: per axis, is |error| shrinking fast on its own?
  Eigen::Vector2d last_abs_error_ = Eigen::Vector2d::Zero();
  std::optional<core::Timestamp> last_frame_stamp_;
  bool converging_v_ = false;
  bool converging_w_ = false;
  bool protective_latched_ = false;
  /// Per sensor, the nearest echo in the path since the protective stop
  /// latched (infinite: none seen, or not latched).
  std::array<double, kMaxSensors> latch_nearest_m_{};
  ObstacleAvoid avoid_;
  std::optional<core::Timestamp> search_start_;
  bool search_round_ = false;     ///< this search met an obstacle on its side: it drives round it
  double search_driven_m_ = 0.0;  ///< travel of this search's drive
  double last_bearing_rad_ = 0.0;
  Trail trail_;
  std::optional<core::Timestamp> trail_seen_;   ///< capture time of the trail's newest point
  std::optional<core::Timestamp> trail_frame_;  ///< the last frame offered to the trail
  double trail_peak_mean_ = 0.0;                ///< running mean of the recorded frames' peaks
  enum class TrailPhase : std::uint8_t { kNone, kLook, kDrive, kFace, kOver };
  TrailPhase trail_phase_ = TrailPhase::kNone;  ///< of this search (kNone: not decided yet)
  double trail_look_yaw_ = 0.0;                 ///< odometry heading when the search started
  std::size_t trail_next_ = 0;                  ///< the trail point the drive steers for
  double trail_s_ = 0.0;                        ///< this search's drive and face time
  double trail_best_m_ = INFINITY;              ///< the least way left along the trail
  double trail_since_best_s_ = 0.0;             ///< time since it shrank by 0.1 m
  Counters counters_{};
};

}  // namespace followd::servo
