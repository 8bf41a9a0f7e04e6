// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the guider needs from the algorithm modules, as small interfaces so
// the state machine can be tested with fakes and each module plugs in through
// a thin adapter (guider/adapters.hpp). Called on one thread (the vision
// worker's, or the servo loop's for MotionLaw), never concurrently.
#include <optional>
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

/// Decides from tracker results that the target is lost (method.md 2.1).
class LossJudge {
 public:
  virtual ~LossJudge() = default;
  /// A new target (or a re-acquired one) is being tracked from `box`.
  virtual void reset(const core::Box& box) = 0;
  /// nullptr while the target is held; otherwise a static reason text.
  virtual const char* judge(const track::TrackResult& r, const cv::Size& image) = 0;
};

/// Finds the same target again after a loss (method.md 2.2-2.3).
class Reacquirer {
 public:
  virtual ~Reacquirer() = default;
  /// Tracking is confident on this frame (feeds the target's memory).
  virtual void on_confident(const cv::Mat& image, const track::TrackResult& r) = 0;
  /// The target was just declared lost at `last_box`.
  virtual void on_lost(const cv::Mat& image, const core::Box& last_box, core::Timestamp stamp) = 0;
  /// One search attempt on a frame. On success the tracker has been resumed
  /// at the returned box (model restored from memory) and tracking continues.
  virtual std::optional<core::Box> search(const cv::Mat& image, core::Timestamp stamp) = 0;
  /// Side the target was last seen going; kUnknown lets the guider decide.
  [[nodiscard]] virtual core::Side search_side() const = 0;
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
  core::Measurement target{};        ///< the latest measurement (its stamps tell staleness)
  core::RangeReading range{};        ///< latest range (valid=false: none)
  hal::DriveFeedback feedback{};
  bool feedback_valid = false;
  bool clear_latch = false;          ///< operator cleared the E-STOP this tick
};

struct MotionOutput {
  core::Twist twist{};
  core::WheelCommand wheels{};
  const char* stop_reason = nullptr; ///< static text while the law holds the robot stopped
  bool latched = false;              ///< the law holds a latched protective stop
};

/// The visual-servo control law (servo::Controller behind an adapter).
/// step() is called at the servo rate and must not allocate or block.
class MotionLaw {
 public:
  virtual ~MotionLaw() = default;
  virtual MotionOutput step(const MotionInput& in) noexcept = 0;
};

}  // namespace followd::guider
