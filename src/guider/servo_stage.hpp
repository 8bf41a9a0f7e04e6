// SPDX-License-Identifier: Apache-2.0
#pragma once
// The servo half of the guider: per servo tick (default 10 ms), the latest
// vision output + range + drive feedback -> control law -> wheel command and
// stop reason. Pure logic with no clock and no I/O (the caller reads the
// drive, calls tick(), writes the command and reports the write's status on
// the next tick), so it runs on fl-servo in `followd run` and inline in
// `replay --deterministic` / `followd sim`:
//
//   guider::ServoStage servo(cfg.guider, law);                // law: a MotionLaw
//   guider::ServoInput in{now, &vision_out, ranges, fb_status, fb, last_cmd_status};
//   const guider::ServoOutput out = servo.tick(in);            // no allocation
//   last_cmd_status = drive.command(out.wheels);
//   report_mailbox.publish(servo.report());                  // back to the vision worker
//
// Safety that belongs here rather than in the law: drive faults and repeated
// bus errors latch an E-STOP; E-STOP from the vision side (operator) is
// forwarded; clear-estop is taken from the vision output's clear_seq so there
// is one command path. The law's protective stop (an obstacle inside the
// stop distance) holds the robot braked; it is released here once the
// obstacle has been clear for `protective_resume_s`, sooner once the path
// is clear for a stop from full speed for `protective_resume_clear_s` (the
// vision side keeps its target meanwhile), or, with 0, latches as an E-STOP
// like the others.
#include <cstdint>
#include <optional>

#include "guider/params.hpp"
#include "guider/ports.hpp"
#include "guider/vision_worker.hpp"
#include "hal/status.hpp"

namespace followd::guider {

struct ServoInput {
  core::Timestamp now{};
  const VisionOutput* vision = nullptr;        ///< latest vision output, nullptr before the first
  std::span<const core::RangeReading> ranges;  ///< latest reading per sensor (may be empty)
  hal::Status feedback_status = hal::Status::kNoData;
  hal::DriveFeedback feedback{};
  hal::Status last_command_status = hal::Status::kOk;  ///< result of the previous command()
};

struct ServoOutput {
  core::Twist twist{};
  core::WheelCommand wheels{};
  const char* stop_reason = nullptr;  ///< static text while stopped for a reason
  MotionMode mode = MotionMode::kStop;
  bool estop_latched = false;
  bool new_measurement = false;         ///< first tick that acts on this frame's output (any state)
  std::uint64_t frame_seq = 0;          ///< the measurement's frame
  core::Duration capture_to_command{};  ///< now - capture stamp (valid when new_measurement)
};

class ServoStage {
 public:
  ServoStage(const GuiderParams& params, MotionLaw& law);

  ServoOutput tick(const ServoInput& in) noexcept;
  [[nodiscard]] ServoReport report() const noexcept { return report_; }
  [[nodiscard]] std::uint64_t bus_errors() const noexcept { return bus_errors_; }

 private:
  void latch(const char* reason) noexcept;

  GuiderParams params_;
  MotionLaw& law_;
  ServoReport report_{};
  /// Whether the law's protective stop may be released now: no obstacle
  /// inside the stop distance for protective_resume_s, or the path clear for
  /// protective_resume_clear_s.
  [[nodiscard]] bool protective_stop_clear(const MotionOutput& law, core::Timestamp now) noexcept;

  bool latched_ = false;                                 ///< stage-level latch (drive fault, bus errors)
  std::optional<core::Timestamp> obstacle_clear_since_;  ///< latched by the law, obstacle gone since
  std::optional<core::Timestamp> path_clear_since_;      ///< latched by the law, path clear since
  bool release_protective_ = false;                      ///< clear the law's latch on the next tick
  const char* latch_reason_ = nullptr;
  int consecutive_errors_ = 0;
  std::uint64_t bus_errors_ = 0;
  std::uint64_t last_frame_seq_ = 0;
  bool have_measurement_ = false;
  core::Timestamp last_tick_{};
  bool ticked_ = false;
};

[[nodiscard]] constexpr MotionMode mode_for(State s) noexcept {
  switch (s) {
    case State::kFollow:
      return MotionMode::kFollow;
    case State::kLost:
      return MotionMode::kHold;
    case State::kSearch:
      return MotionMode::kSearch;
    case State::kEstop:
      return MotionMode::kEstop;
    default:
      return MotionMode::kStop;
  }
}

}  // namespace followd::guider
