// SPDX-License-Identifier: Apache-2.0
#pragma once
// followd-eval --long-term (issue 4): out-of-view events made with a virtual
// camera on OTB sequences. A crop window (crop_fraction of the frame width,
// full height) follows the target, then at seeded moments pans away at
// pan_speed until the target is fully outside, keeps it outside for
// absent_frames frames, and pans back: the way a robot's camera loses a
// person. The pan is the ego-motion the re-detector may use.
// Diagnostics: FOLLOWD_LT_TRACE=<sequence name> (or all) prints one line per frame
// of that sequence to stderr (truth, reported box, tracker response, the
// re-detector's pass: candidates, best response, thresholds, time).
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "eval.hpp"
#include "redetect/params.hpp"

namespace followd::eval {

struct LongTermOptions {
  redetect::RedetectParams redetect;
  std::uint64_t seed = 1;
  double crop_fraction = 0.6;            ///< crop width / frame width
  std::int64_t absent_frames = 20;       ///< K: frames the target is kept fully outside
  double pan_fraction_per_frame = 0.03;  ///< pan speed, fraction of the frame width per frame
  double fps = 30.0;                     ///< frame rate assumed for "seconds lost"
  int recovery_window = 15;              ///< frames after full return allowed for re-acquisition
  /// false: the re-detector's budget is charged by a fixed cost model, so
  /// every run makes the same decisions (reproducible figures); true: by
  /// the wall clock, as the daemon does (results then vary with the load).
  bool wall_clock_budget = false;
};

struct OutOfViewEvent {
  int pan_start = 0;      ///< first frame of the pan away
  int absent_begin = 0;   ///< first frame with the target fully outside
  int absent_end = 0;     ///< one past the last such frame
  int back_in_view = -1;  ///< first frame after absent_end fully inside (-1: never)
  bool pan_right = true;  ///< camera moved right (target left on the left side)
};

struct CameraPlan {
  int crop_w = 0;
  std::vector<int> offset_px;  ///< crop left edge per frame
  std::vector<OutOfViewEvent> events;
};

/// The virtual camera for one sequence; deterministic in (truth, seed).
[[nodiscard]] CameraPlan plan_camera(const std::vector<core::Box>& truth, cv::Size frame,
                                     const LongTermOptions& opt, std::uint64_t seed);

/// Runs every tracker of `opt.trackers` (a KcfTracker gets followd's loss
/// detector + re-detector, with and without ego-motion; others run as they
/// are) on every sequence. Prints the events and the table, writes JSON.
[[nodiscard]] int run_long_term_eval(const EvalOptions& opt, const LongTermOptions& lt);

/// Tracker list used when --trackers is not given.
inline constexpr const char* kLongTermTrackers = "followd,opencv-tld,opencv-csrt,opencv-kcf";

}  // namespace followd::eval
