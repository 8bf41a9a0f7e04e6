// SPDX-License-Identifier: Apache-2.0
#pragma once
// The vision half of the guider: per frame, tracker + loss judge +
// re-acquirer + acquisition + the follow state machine (guider/state.hpp).
// Pure logic, single-threaded, no clock of its own (time comes from frame
// stamps, so replay is deterministic). The same object runs on fl-vision in
// `followd run` and inline in `replay --deterministic` / `followd sim`:
//
//   guider::VisionParts parts{tracker, &detector, &loss_judge, &reacquirer};
//   guider::VisionWorker vision(cfg.guider, cfg.camera, parts);
//   vision.command({guider::CommandKind::kStart, true, box});  // from the operator
//   guider::VisionOutput out = vision.process(frame, servo_report);
//   guider::Transition t;
//   while (vision.pop_transition(t)) log(t);                  // any one other thread
//
// The output goes to the servo stage (guider/servo_stage.hpp) through a
// core::Mailbox; the servo stage's report comes back the same way and
// latches E-STOP here.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/camera_model.hpp"
#include "core/spsc_ring.hpp"
#include "guider/params.hpp"
#include "guider/ports.hpp"
#include "guider/state.hpp"
#include "hal/camera.hpp"

namespace followd::guider {

/// Borrowed algorithm objects; they must outlive the worker. Only the
/// tracker is required: without a detector `start` needs a box, without a
/// re-acquirer a lost target is searched for (turn) but never found.
struct VisionParts {
  track::Tracker& tracker;
  PersonDetector* detector = nullptr;
  LossJudge* loss = nullptr;
  Reacquirer* reacquirer = nullptr;
};

/// What the servo stage (and status, and replay output) gets per frame.
struct VisionOutput {
  core::Measurement measurement{};  ///< kTracking only in FOLLOW
  State state = State::kIdle;
  std::uint32_t clear_seq = 0;  ///< bumps on every accepted clear-estop
  core::Timestamp processed{};  ///< clock time when processing finished (latency)
  double search_ms = 0.0;       ///< wall time of this frame's re-detection pass, 0 when none ran
};

/// What the servo stage reports back (fl-servo -> fl-vision mailbox).
struct ServoReport {
  bool estop_latched = false;
  const char* stop_reason = nullptr;
  std::uint32_t clear_seq_applied = 0;  ///< last clear_seq the servo stage acted on
  /// The robot's heading since the servo stage started (rad, CCW positive):
  /// its yaw rate integrated over the ticks, the measured one where the drive
  /// reports it (see MotionOutput::yaw_rate_rad_s). Differences of it are the
  /// rotation since a loss, the re-detector's ego-motion.
  double heading_rad = 0.0;
  /// The distance it has driven since then (m, forward positive): its
  /// forward speed integrated the same way (the loss judge's odometry).
  double travel_m = 0.0;
  /// The law extends this search's time-out by this much (its drive along
  /// the target's trail so far, MotionOutput::search_extension_s).
  double search_extension_s = 0.0;
};

class VisionWorker {
 public:
  VisionWorker(const GuiderParams& params, const core::CameraParams& camera, VisionParts parts);

  /// Applies an operator command before the next frame. Returns why it was
  /// refused (and then changes nothing), or nullptr.
  Refusal command(const Command& c);
  /// Whether command(c) would be accepted in `state`. Safe to call from
  /// another thread (reads only configuration), so a control thread can
  /// answer a request before the worker applies it.
  [[nodiscard]] Refusal validate(const Command& c, State state) const;

  /// One frame. `servo` is the servo stage's latest report; `now` the clock
  /// time after processing (only used for the processed stamp).
  VisionOutput process(const hal::Frame& frame, const ServoReport& servo, core::Timestamp now);

  [[nodiscard]] State state() const noexcept { return state_; }
  [[nodiscard]] const VisionOutput& last_output() const noexcept { return out_; }
  /// Consumer side of the transition log (one thread other than the worker's
  /// may drain it; the worker never blocks on it: the oldest entries drop).
  [[nodiscard]] bool pop_transition(Transition& t) noexcept { return log_.try_pop(t); }
  [[nodiscard]] std::uint64_t transitions_dropped() const noexcept { return log_.dropped(); }

 private:
  void enter(State to, const char* reason);
  void acquire_step(const hal::Frame& frame);
  void follow_step(const hal::Frame& frame);
  void lost_step(const hal::Frame& frame);
  bool start_tracking(const hal::Frame& frame, const core::Box& box, const char* reason);
  /// The search side: an image edge the box touched at the loss (`at_loss`
  /// or the last held box), else the re-acquirer's, else the box's motion.
  [[nodiscard]] core::Side decide_side(const core::Box& at_loss, const cv::Size& image) const;
  /// `heading_rad` as the horizontal scene shift it causes in `image` (small
  /// angles: fx x angle; turning left, CCW, moves the scene right).
  [[nodiscard]] double heading_px(const cv::Mat& image, double heading_rad) const noexcept;
  [[nodiscard]] double heading_px(const cv::Mat& image) const noexcept {
    return heading_px(image, heading_rad_);
  }

  GuiderParams params_;
  core::CameraParams camera_;
  VisionParts parts_;
  State state_ = State::kIdle;
  VisionOutput out_{};
  core::SpscRing<Transition, 64> log_;

  // Per-state memory.
  std::optional<Command> pending_;  ///< start/stop waiting for the next frame
  core::Timestamp state_since_{};   ///< stamp of the frame that entered the state
  core::Timestamp lost_since_{};    ///< stamp of the frame the target was lost on
  core::Timestamp frame_stamp_{};   ///< stamp of the frame being processed
  std::uint64_t frame_seq_ = 0;
  bool have_frame_ = false;
  std::vector<core::Box> people_;       ///< detector scratch
  std::optional<core::Box> candidate_;  ///< acquisition candidate
  /// Lost: the re-acquirer's candidate being confirmed (Measurement::candidate),
  /// where and when it was last reported, with the heading then (px).
  struct HeldCandidate {
    core::Point2 center{};
    core::Timestamp seen{};
    double heading_px = 0.0;
  };
  std::optional<HeldCandidate> held_candidate_;
  /// The held candidate in `image` now, if it was seen within candidate_hold_s and is in the image.
  [[nodiscard]] std::optional<core::Point2> held_candidate(const cv::Mat& image) const noexcept;
  /// Lost: the re-acquirer's predicted place on the last searched frame
  /// (Reacquirer::search_aim), clamped into the image; faced when no candidate is held.
  std::optional<core::Point2> aim_;
  int confirmed_ = 0;
  double tracker_heading_rad_ = 0.0;  ///< the heading at the tracker's last frame (init, update, resume)
  core::Box last_box_{};              ///< last confident box
  double last_dx_px_ = 0.0;           ///< its horizontal velocity, px/frame
  core::Side side_ = core::Side::kUnknown;
  track::TrackResult last_result_{};
  double heading_rad_ = 0.0;          ///< latest servo report's heading
  double travel_m_ = 0.0;             ///< and travel
  double search_extension_s_ = 0.0;   ///< and the search time-out's extension
  double heading_at_loss_rad_ = 0.0;  ///< its value on the frame the target was lost
};

}  // namespace followd::guider
