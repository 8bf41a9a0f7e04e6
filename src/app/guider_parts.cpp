// SPDX-License-Identifier: Apache-2.0
#include "app/guider_parts.hpp"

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

}  // namespace

void RedetectorPorts::follow_candidate(const cv::Mat& image, bool found) {
  candidate_.reset();
  if (found) return;
  if (const std::optional<core::Point2> pending = rd_.pending_center()) {
    candidate_ = pending;
    return;
  }
  if (rd_.last_pass().detections < 0) return;  // the detector did not look this pass
  const redetect::ColourSignature& colours = rd_.memory().frozen_colour();
  const core::Box& target = rd_.last_box();
  // The colour tier's bar (rule 3): the clothes are the target's, by its
  // own similarity between snapshots (1, the strictest, while not learnt).
  const double level = rd_.memory().colour_level();
  double best = rules_.colour_tier_colour * (level > 0.0 ? level : 1.0);
  if (!colours.valid() || !(target.h_px > 0.0)) return;
  // The pass's size range (widened with the time since the person was seen).
  const double range = rd_.last_pass().size_ratio > 0.0 ? rd_.last_pass().size_ratio : rules_.max_size_ratio;
  for (const redetect::Detection& d : rd_.last_detections()) {
    const double ratio = d.box.h_px / target.h_px;
    if (ratio > range || ratio < 1.0 / range) continue;
    const double similarity = redetect::ColourSignature::of(image, d.box).similarity(colours);
    if (similarity >= best) {
      best = similarity;
      candidate_ = d.box.center();
    }
  }
}

void GuiderParts::warm_up(cv::Size frame) {
  cv::Mat image(frame, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  const core::Box box{0.4 * frame.width, 0.3 * frame.height, 0.1 * frame.width, 0.4 * frame.height};
  if (tracker->init(image, box)) (void)tracker->update(image);
  std::vector<core::Box> people;
  if (detector) detector->detect(image, people);
}

GuiderParts make_guider_parts(const Config& cfg) {
  GuiderParts p;
  // KcfTracker directly (not track::make_tracker): the re-detection memory
  // needs its filter model (redetect::KcfAppearance).
  p.tracker = std::make_unique<track::KcfTracker>(cfg.tracker, "followd");
  p.detector = std::make_unique<HogAcquisition>(cfg.redetect.detector);
  p.redetection = std::make_unique<Redetection>(
      cfg.redetect, *p.tracker,
      redetect::DepthModel{cfg.camera.fy_px, static_cast<double>(cfg.camera.height_px),
                           cfg.servo.person_height_m, cfg.camera.fx_px,
                           static_cast<double>(cfg.camera.width_px)});
  return p;
}

}  // namespace followd::app
