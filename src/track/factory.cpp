// SPDX-License-Identifier: Apache-2.0
#include "track/factory.hpp"

#include "track/kcf_tracker.hpp"
#include "track/opencv_peers.hpp"

namespace followd::track {

std::unique_ptr<Tracker> make_tracker(const std::string& name, const TrackerParams& params) {
  TrackerParams p = params;
  if (name == "followd") return std::make_unique<KcfTracker>(p, name);
  if (name == "followd-notcb") {
    p.use_tcb_mask = false;
    return std::make_unique<KcfTracker>(p, name);
  }
  if (name == "followd-noscale") {
    p.use_scale = false;
    return std::make_unique<KcfTracker>(p, name);
  }
  return make_opencv_peer(name);
}

std::vector<std::string> tracker_names() {
  return {"followd",     "followd-notcb", "followd-noscale",   "opencv-kcf", "opencv-kcf0",
          "opencv-csrt", "opencv-mosse",  "opencv-medianflow", "opencv-mil", "opencv-tld"};
}

}  // namespace followd::track
