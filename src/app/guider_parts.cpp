// SPDX-License-Identifier: Apache-2.0
#include "app/guider_parts.hpp"

#include <opencv2/tracking.hpp>

#include "redetect/detector.hpp"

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

/// redetect's HOG people detector over the whole frame, for acquisition.
class HogAcquisition final : public guider::PersonDetector {
 public:
  explicit HogAcquisition(const redetect::DetectorParams& p) : hog_(p) {}
  void detect(const cv::Mat& image, std::vector<core::Box>& people) override {
    hog_.detect(image, redetect::SearchRegion{cv::Rect(0, 0, image.cols, image.rows), 0.0}, found_);
    people.clear();
    for (const auto& d : found_) people.push_back(d.box);
  }

 private:
  redetect::HogPeopleDetector hog_;
  std::vector<redetect::Detection> found_;
};

}  // namespace

GuiderParts make_guider_parts(const Config& cfg) {
  GuiderParts p;
  p.tracker = std::make_unique<OpenCvKcf>();
  p.detector = std::make_unique<HogAcquisition>(cfg.redetect.detector);
  // No loss judge while the interim tracker reports no PSR: the worker's
  // fallback (the tracker's lost flag, the box leaving the image) decides.
  return p;
}

}  // namespace followd::app
