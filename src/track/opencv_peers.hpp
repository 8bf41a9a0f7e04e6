// SPDX-License-Identifier: Apache-2.0
#pragma once
// OpenCV's trackers behind our Tracker interface, for comparison only. They
// report no response value: peak is 1 while the peer claims success, 0 when
// it reports failure (then `lost` is set and the last box is kept).
#include <memory>
#include <string>

#include "track/tracker.hpp"

namespace followd::track {

/// nullptr unless `name` is one of the opencv-* names of factory.hpp.
[[nodiscard]] std::unique_ptr<Tracker> make_opencv_peer(const std::string& name);

}  // namespace followd::track
