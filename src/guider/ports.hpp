// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the guider needs from the algorithm modules, as small interfaces so
// the state machine can be tested with fakes and each module plugs in through
// a thin adapter (app/guider_parts.hpp). Called on one thread (the vision
// worker's, or the servo loop's for MotionLaw), never concurrently.
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "core/message.hpp"
#include "hal/drive.hpp"
#include "track/tracker.hpp"

namespace followd::guider {

/// Pedestrian detector used for acquisition (redetect's HOG detector).
class PersonDetector {
 public:
  virtual ~PersonDetector() = default;
  /// Replaces `people` with the person boxes found in `image` (BGR).
  virtual void detect(const cv::Mat& image, std::vector<core::Box>& people) = 0;
};

/// Decides from tracker results that the target is lost (method.md 2.1),
/// and keeps the target's memory from the confident frames (2.1 "Memory").
/// Without one, the worker's fallback is the tracker's own lost flag and the
/// box centre leaving the image.
class LossJudge {
 public:
  virtual ~LossJudge() = default;
  /// A new target is being tracked from `box` (forget the previous one).
  virtual void start(const cv::Mat& image, const core::Box& box) = 0;
  /// Every tracked frame (`stamp`: its capture time; `heading_px`: the
  /// robot's heading then as the horizontal scene shift it causes, fx x
  /// heading in rad, CCW positive, from any fixed origin, so that the
  /// rotation between two frames is the difference; `travel_m`: the
  /// distance it has driven, forward positive, from any fixed origin):
  /// nullptr while the target is held, else a static reason text.
  virtual const char* judge(const cv::Mat& image, const track::TrackResult& r, core::Timestamp stamp,
                            double heading_px, double travel_m) = 0;
  /// After a judge() that held the target: a box the tracker should
  /// continue from (the person measured at another size), once.
  [[nodiscard]] virtual std::optional<core::Box> rescale_request() { return std::nullopt; }
  /// The tracker now tracks `box` (after a rescale_request()).
  virtual void rescaled(const core::Box& /*box*/) {}
};

/// Finds the same target again after a loss (method.md 2.2-2.3).
class Reacquirer {
 public:
  virtual ~Reacquirer() = default;
  /// One search attempt on a frame, `seconds_lost` after the loss. `ego_px`:
  /// horizontal image shift of the scene caused by the robot's own rotation
  /// since the loss (positive: the scene moved right, i.e. the robot turned
  /// left), 0 when unknown. `travel_m`: the distance the robot has driven
  /// (odometry as LossJudge::judge's, any fixed origin): with the rotation it
  /// tells where the robot stands now, so a candidate's place on the ground
  /// is in the frame of the target's places before the loss while the search
  /// drives. On success the tracker has been resumed at the returned box
  /// (model restored from memory) and the loss judge is tracking again.
  virtual std::optional<core::Box> search(const cv::Mat& image, double seconds_lost, double ego_px,
                                          double travel_m) = 0;
  /// Side the target was last seen going; kUnknown lets the worker decide.
  [[nodiscard]] virtual core::Side search_side() const = 0;
  /// After a search() that found nothing yet: the centre (image px of that
  /// frame) of a candidate the re-acquirer is confirming over further
  /// passes, nullopt when none. The servo keeps it in view meanwhile.
  [[nodiscard]] virtual std::optional<core::Point2> pending_candidate() const { return std::nullopt; }
  /// After a search() that found nothing: where the target is predicted to
  /// be now (image px of that frame, possibly beyond it), nullopt when the
  /// re-acquirer has no prediction. With no candidate pending the search
  /// turn faces it instead of sweeping at a constant rate.
  [[nodiscard]] virtual std::optional<core::Point2> search_aim() const { return std::nullopt; }
  /// After a search() that found nothing: a candidate passed every rule on
  /// that pass and its confirmation (further passes) is under way.
  [[nodiscard]] virtual bool confirming() const { return false; }
  /// Wall time of the last search() call in ms (for the budget metrics).
  [[nodiscard]] virtual double last_search_ms() const { return 0.0; }
};

/// What the servo loop asks of the control law each tick.
enum class MotionMode : std::uint8_t {
  kStop,    ///< no target (IDLE, ACQUIRE, STOPPED): come to rest
  kHold,    ///< target just lost: brake, do not turn yet
  kFollow,  ///< servo on `target`
  kSearch,  ///< active search turn toward `search_side`
  kEstop,   ///< latched safety stop: strongest deceleration to zero
};

struct MotionInput {
  core::Timestamp now{};
  MotionMode mode = MotionMode::kStop;
  core::Measurement target{};                  ///< the latest measurement (its stamps tell staleness)
  std::span<const core::RangeReading> ranges;  ///< latest reading of each ultrasonic sensor
  hal::DriveFeedback feedback{};
  bool feedback_valid = false;
  bool clear_latch = false;  ///< operator cleared the E-STOP this tick
};

struct MotionOutput {
  core::Twist twist{};
  /// The robot's yaw rate this tick, CCW positive: measured from the drive's
  /// feedback when it is valid, else the commanded one (for the ego-motion).
  double yaw_rate_rad_s = 0.0;
  /// And its forward speed, the same way (for the odometry).
  double speed_m_s = 0.0;
  core::WheelCommand wheels{};
  const char* stop_reason = nullptr;  ///< static text while the law holds the robot stopped
  bool latched = false;               ///< the law holds a latched protective stop
  bool obstacle = false;              ///< an obstacle is inside the stop distance now (the latch's cause)
  bool path_clear = false;            ///< no echo in the path within the full-speed stop distance
  bool moved_off = false;             ///< latched, and what blocked the path measured walking off
  /// The search's time-out is extended by this (the law's drive along the
  /// target's trail so far this search; 0 outside one).
  double search_extension_s = 0.0;
};

/// The visual-servo control law (servo::Controller behind an adapter).
/// step() is called at the servo rate and must not allocate or block.
class MotionLaw {
 public:
  virtual ~MotionLaw() = default;
  virtual MotionOutput step(const MotionInput& in) noexcept = 0;
};

}  // namespace followd::guider
