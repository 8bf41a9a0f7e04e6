// SPDX-License-Identifier: Apache-2.0
#pragma once
// Is the tracked box still on a person? The tracker's confidence cannot tell:
// a correlation filter that slid onto static background and learnt it there
// answers with a peak as high as on the target (0.93-0.97 for minutes in the
// simulator's long walk, robot at rest), and nothing jumps or leaves the
// image. So every `presence_period_s` the people detector looks at a region
// around the box (the box grown by `presence_margin` box heights, the person
// expected at the box's height, so small people are magnified); a detection
// covering the box (or covered by it) by `presence_overlap` of the smaller of
// the two is a hit. A run of checks without a hit declares the target
// absent. The detector misses real people (pose, partial view, size), so a
// single miss says little; the run of misses spanning seconds is what is
// trusted, and a hit ends the run. How long a run must be depends on how
// often the detector has been finding this target: at the hit rate r
// observed on it (hits / checks up to the last hit), a target still in view
// gives n misses in a row with chance (1 - r)^n, so n is the shortest run
// with that chance under `presence_false_loss`, at least `presence_misses`
// and at most `presence_max_misses` (the simulator's quick scenario: a
// figure found in a few checks of a hundred was declared absent three times
// in full view with a fixed 24). The check is armed by its first
// hit on a target: a target the detector has never once found on its box (a
// head, a crouching surfer, a figure it cannot see at all such as the
// simulator's) gives no evidence that the detector could see it, so its
// misses decide nothing.
//
// A stalled box shortens the run. When the occluder a person walks behind
// takes the box, the box stops in the scene while the person walks on: the
// human long walk at 171 s and the pillar scenario at 15 s, robot stopped 2 m
// behind, box on the occluder with a rising peak, no hit for the 6 s of the
// floor, the person back in view and walking away meanwhile. With the
// robot's odometry (EgoMotion) the check sees that: the box's scene position
// (image x minus the heading's shift) and height, and the robot's travel,
// unchanged for `stall_s` since they stopped changing or since the last
// hit, whichever is later, i.e. the box was last on the person while it
// moved (or just as it stopped: the corner scenario's last hit came as the
// box slid onto the wall) and is now on something still that the detector
// does not find a person on. Then the run needed is the hit-rate run with
// the floor `stall_misses` instead of `presence_misses`. A person who
// pauses in front of the stopped robot stalls the box too, but the detector
// finds an upright person standing still (its best case), and every hit
// restarts the stall's clock. Without odometry (a video) there is no stall.
//
//   PresenceCheck presence(loss_params, detector);
//   presence.reset();                             // a new target
//   presence.restart();                           // the same target again (re-detected)
//   every tracked frame:
//     if (presence.update(frame, box, now_s).absent) -> lost, LossCause::kNoPerson
//
// A box she walked out from under is seen sooner. When a check right after a
// hit finds the person of that hit still where it found her, but not on the
// box, and the box has moved away from her since by more than
// `slid_off_widths` box widths, the box stayed on the background while she
// walked on (the long-term eval's PETS without ego-motion: a box 0.3 widths
// off her, retrained while she stood beside a sign, stayed on the sign as she
// walked off; the check after the last hit found her 0.8 widths beside it),
// and the target is absent at once. Where the hit found her is taken in the
// scene when the heading is known (a still person moves in the image with
// the heading), in the image when not; her offset from the box needs neither.
//
// Real-time: frames without a check cost nothing; a check is one detector
// pass on the region (the HOG pyramid allocates inside OpenCV), bounded by
// `presence_budget_ms`: the region's margin shrinks until the expected time
// fits (expected: the cost model's figure when one is set, else the measured
// time per region area in box heights squared, which the detector's
// magnification to the box's height keeps about constant); a check that
// cannot fit is skipped. The time is measured on the clock it is given (the
// system's CLOCK_MONOTONIC unless a test steps one).
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "core/periodic.hpp"
#include "hal/clock.hpp"
#include "redetect/detector.hpp"
#include "redetect/params.hpp"

namespace followd::redetect {
class PassCostModel;
}

namespace followd::redetect {

struct PresenceVerdict {
  bool checked = false;                 ///< the detector ran on this frame
  bool person = false;                  ///< it found a person on the box (only when checked)
  bool absent = false;                  ///< armed, and misses_needed() checks in a row found nobody
  bool skipped = false;                 ///< a check was due but did not fit the budget
  bool stalled = false;                 ///< the box was stalled (see the top) when checked
  bool slid_off = false;                ///< the box slid off the person of the last hit (see the top)
  double person_h_px = 0.0;             ///< height of the detection that is the person (when person)
  std::optional<core::Box> person_box;  ///< the detection that is the person (when person)
  /// Set when `anchor_hits` hits in a row gave the person a height agreeing
  /// with each other and beyond `anchor_margin` of the box's (after a cut
  /// growth, taller by `anchor_continue_margin`): the box the tracker should
  /// have, the run's mean ratio (a growth at most `anchor_max_growth`) times
  /// this box's height, the box's aspect, centred on this check's detection. Not on the box's
  /// centre: a box grown wrong has usually grown to one side (the human long
  /// walk, 144 s: a box 400 px tall reaching 110 px below the image, resized
  /// about its centre, sat on the legs and the ground; every later check
  /// missed the person).
  std::optional<core::Box> anchor;
};

/// The robot's own motion up to a frame, from any fixed origin (odometry).
struct EgoMotion {
  double heading_px = 0.0;  ///< heading as the horizontal scene shift it causes: fx x rad, CCW positive
  double travel_m = 0.0;    ///< distance driven, forward positive
};

/// The miss run that declares a target absent after `hits` hits in the
/// `checks_to_last_hit` checks up to the last one (see the top): at least
/// `floor` (`presence_misses`; `stall_misses` for a stalled box).
[[nodiscard]] std::int64_t misses_needed(const LossParams& params, std::int64_t hits,
                                         std::int64_t checks_to_last_hit, std::int64_t floor) noexcept;

class PresenceCheck {
 public:
  /// `clock` times the detector calls (their measured cost plans the next
  /// check's region); it must outlive the check.
  PresenceCheck(const LossParams& params, Detector& detector,
                const hal::Clock& clock = hal::monotonic_system_clock());
  /// A new target: unarmed, the miss run forgotten, the first check one
  /// period after the next frame (the start box is trusted).
  void reset() noexcept;
  /// The same target again (re-detected): the miss run and the clock
  /// restart, the arming is kept (the detector has seen this person).
  void restart() noexcept;
  /// Every tracked frame, with the tracker's box on it, the frame's time and
  /// the robot's odometry then (nullopt: unknown, no stall).
  [[nodiscard]] PresenceVerdict update(const cv::Mat& frame, const core::Box& box, double now_s,
                                       std::optional<EgoMotion> ego = std::nullopt);

  [[nodiscard]] bool enabled() const noexcept { return params_.presence_period_s > 0.0; }
  /// The detector has found the person on the box at least once since reset().
  [[nodiscard]] bool armed() const noexcept { return armed_; }
  /// Checks in a row without a person (0 after a hit).
  [[nodiscard]] std::int64_t misses() const noexcept { return misses_; }
  /// The miss run that would declare the target absent now.
  [[nodiscard]] std::int64_t misses_needed() const noexcept;
  /// The box and the robot have been still for `stall_s`, with no hit in
  /// that time (see the top), as of the last update().
  [[nodiscard]] bool stalled() const noexcept { return stalled_; }
  /// Hit rate observed on this target: hits / checks up to the last hit (0 before one).
  [[nodiscard]] double hit_rate() const noexcept;
  /// Checks skipped because they did not fit the budget, since reset().
  [[nodiscard]] std::int64_t skipped() const noexcept { return skipped_; }
  /// Charges the detector call by `model` instead of the clock (nullptr:
  /// the clock); the model must outlive the check.
  void set_cost_model(const PassCostModel* model) noexcept { cost_model_ = model; }
  /// The last check's detector time in ms on the check's clock.
  [[nodiscard]] double last_check_ms() const noexcept { return last_ms_; }
  /// The verdict of the last check that ran, and how many ran since reset()
  /// (for traces: a caller sees whether a frame ran one).
  [[nodiscard]] const PresenceVerdict& last_checked() const noexcept { return last_checked_; }
  [[nodiscard]] std::int64_t checks() const noexcept { return checks_; }

  /// Where the detector looks for the person on `box`: the box grown by
  /// `margin_heights` (default `presence_margin`), clipped to `frame` unless
  /// `presence_pad`: then it may reach beyond the image and the detector pads
  /// it (HOG's window is 1.25 person heights tall, so a person whose feet or
  /// head are cut off by the image edge, or who is taller than the image,
  /// only fits a window that reaches beyond it).
  [[nodiscard]] cv::Rect region(const core::Box& box, cv::Size frame,
                                double margin_heights = -1.0) const noexcept;
  /// The region of a check now, its margin fitted to the budget; empty when
  /// even the least margin would not fit.
  [[nodiscard]] cv::Rect budgeted_region(const core::Box& box, cv::Size frame) const;

  /// The people the last check's detector found in its region (the person
  /// on the box among them when it was a hit).
  [[nodiscard]] const std::vector<Detection>& people() const noexcept { return found_; }
  /// Whether one of `people` is the person on `box`.
  [[nodiscard]] bool covers(const core::Box& box, const std::vector<Detection>& people) const noexcept;
  /// The one of `people` that is the person on `box` (the largest overlap
  /// as a fraction of the smaller box), or nullptr.
  [[nodiscard]] const Detection* person_on(const core::Box& box,
                                           const std::vector<Detection>& people) const noexcept;

 private:
  LossParams params_;
  Detector& detector_;
  const hal::Clock& clock_;  ///< times the detector calls; the schedule runs on the frames' time
  std::vector<Detection> found_;
  /// The checks' clock, started on the first frame after reset()/restart().
  std::optional<core::PeriodicSchedule> schedule_;
  /// Expected ms of a detector call on `roi` for a person `h_px` tall (0: unknown).
  [[nodiscard]] double expected_ms(const cv::Rect& roi, double h_px) const;
  /// The person height the next check's detector is told to expect on `box`
  /// (SearchRegion::person_h_px, which centres the detector's scale pyramid):
  /// the box's height scaled as the last check found the person. Told the
  /// box's own height, HOG measured a figure 0.67x its box as 0.83x (the
  /// human long walk, 40-60 s): the person sits at the pyramid's bottom
  /// (box / max_size_ratio) and the windows merged around it are all
  /// larger, so the re-anchor (needs > anchor_margin off) never acted.
  [[nodiscard]] double expected_person_h(const core::Box& box) const noexcept;
  /// The scale re-anchor's run on a hit with this height ratio (detected /
  /// box); the anchor ratio when the run completes (a growth at most
  /// anchor_max_growth), else 0.
  double anchor_on_hit(double ratio) noexcept;

  /// Follows the box and the robot: where the still span began, whether a
  /// hit came since, and stalled_.
  void follow_stillness(const core::Box& box, cv::Size frame, double now_s,
                        const std::optional<EgoMotion>& ego) noexcept;
  /// Whether `box` at `ego` is where the still span began (within
  /// `stall_shift_heights`, the robot within `stall_travel_m`).
  [[nodiscard]] bool still_since_start(const core::Box& box, const EgoMotion& ego) const noexcept;

  /// Whether a miss finds the person of the hit before (last_hit_) beside `box` instead (see the top).
  [[nodiscard]] bool slid_off(const core::Box& box, const std::optional<EgoMotion>& ego) const noexcept;
  /// The check before was a hit: the person it found on the box, the box, and the heading then.
  struct Hit {
    core::Box person{};
    core::Box box{};
    std::optional<double> heading_px;
  };
  std::optional<Hit> last_hit_;

  struct StillSpan {
    core::Box box{};
    EgoMotion ego{};
    /// When the box and the robot stopped moving, or the last hit in the
    /// span if later: the stall is timed from it.
    double off_person_s = 0.0;
  };
  std::optional<StillSpan> still_;
  bool stalled_ = false;
  bool armed_ = false;
  std::int64_t misses_ = 0;
  std::int64_t checks_ = 0;              ///< since reset()
  std::int64_t hits_ = 0;                ///< since reset()
  std::int64_t checks_to_last_hit_ = 0;  ///< checks_ at the last hit
  std::int64_t skipped_ = 0;
  double last_ms_ = 0.0;
  PresenceVerdict last_checked_;
  const PassCostModel* cost_model_ = nullptr;
  /// Running mean and mean deviation of the measured ms per unit of region
  /// area (box heights squared).
  double ms_per_unit_ = 0.0;
  double ms_per_unit_dev_ = 0.0;
  double person_ratio_ = 1.0;    ///< the last hit's person / box height (1 after a miss)
  std::int64_t anchor_run_ = 0;  ///< hits in a row agreeing on another height
  double anchor_sum_ = 0.0;      ///< sum of their ratios
  /// The last re-anchor was a growth cut to anchor_max_growth, and no hit has
  /// found the person within anchor_continue_margin of the box since.
  bool growth_owed_ = false;
};

}  // namespace followd::redetect
