// SPDX-License-Identifier: Apache-2.0
#include "app/guider_parts.hpp"

#include <opencv2/tracking.hpp>

namespace followd::app {
namespace {

// INTERIM until track::KcfTracker lands on main: OpenCV's own KCF behind the
// track::Tracker contract, so the pipeline can run end to end. It reports
// no confidence (peak 1/0, PSR 0): found or lost only.
class OpenCvKcf final : public track::Tracker {
 public:
  bool init(const cv::Mat& frame, const core::Box& box) override {
    if (frame.empty() || !box.valid()) return false;
    tracker_ = cv::TrackerKCF::create();
    tracker_->init(frame, cv::Rect(cv::Rect2d(box.x_px, box.y_px, box.w_px, box.h_px)));
    last_ = box;
    return true;
  }
  track::TrackResult update(const cv::Mat& frame) override {
    if (!tracker_ || frame.empty()) return {last_, 0.0, 0.0, true};
    cv::Rect r;
    const bool found = tracker_->update(frame, r);
    if (found) last_ = {static_cast<double>(r.x), static_cast<double>(r.y),
                        static_cast<double>(r.width), static_cast<double>(r.height)};
    return {last_, found ? 1.0 : 0.0, 0.0, !found};
  }
  [[nodiscard]] std::string name() const override { return "opencv-kcf"; }

 private:
  cv::Ptr<cv::TrackerKCF> tracker_;
  core::Box last_{};
};

}  // namespace

GuiderParts make_guider_parts(const Config& /*cfg*/) {
  GuiderParts p;
  p.tracker = std::make_unique<OpenCvKcf>();
  return p;
}

}  // namespace followd::app
