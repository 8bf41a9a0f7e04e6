// SPDX-License-Identifier: Apache-2.0
#pragma once
// Trackers by name: ours ("followd", "followd-notcb", "followd-noscale") and
// OpenCV 4.6's as peers ("opencv-kcf", "opencv-kcf0", "opencv-csrt",
// "opencv-mosse", "opencv-medianflow", "opencv-mil", "opencv-tld").
#include <memory>
#include <string>
#include <vector>

#include "track/params.hpp"
#include "track/tracker.hpp"

namespace followd::track {

/// nullptr for an unknown name.
[[nodiscard]] std::unique_ptr<Tracker> make_tracker(const std::string& name, const TrackerParams& params);
/// Every name make_tracker() knows.
[[nodiscard]] std::vector<std::string> tracker_names();

}  // namespace followd::track
