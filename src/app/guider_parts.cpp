// SPDX-License-Identifier: Apache-2.0
#include "app/guider_parts.hpp"

#include "redetect/detector.hpp"
#include "redetect/loss_detector.hpp"
#include "track/factory.hpp"

namespace followd::app {
namespace {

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

/// redetect's loss decision (confidence run, box leaving, jumps).
class LossDecision final : public guider::LossJudge {
 public:
  explicit LossDecision(const redetect::LossParams& p) : loss_(p) {}
  void start(const cv::Mat&, const core::Box&) override { loss_.reset(); }
  const char* judge(const cv::Mat& image, const track::TrackResult& r) override {
    const redetect::LossVerdict v = loss_.update(r, image.size());
    return v.lost ? redetect::to_string(v.cause) : nullptr;
  }

 private:
  redetect::LossDetector loss_;
};

}  // namespace

GuiderParts make_guider_parts(const Config& cfg) {
  GuiderParts p;
  p.tracker = track::make_tracker("followd", cfg.tracker);  // KCF + TCB mask + scale
  p.detector = std::make_unique<HogAcquisition>(cfg.redetect.detector);
  p.loss = std::make_unique<LossDecision>(cfg.redetect.loss);
  // Re-acquisition (redetect::Redetector) needs the tracker's filter behind
  // redetect::Appearance (KcfAppearance), not on main yet: a lost target is
  // searched for by turning, then the robot stops after the time-out.
  return p;
}

}  // namespace followd::app
