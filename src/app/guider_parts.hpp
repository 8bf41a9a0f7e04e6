// SPDX-License-Identifier: Apache-2.0
#pragma once
// Builds the vision algorithms the guider's ports need (tracker, person
// detector, loss judge, re-acquirer) from the configuration, for `followd
// run`, `followd replay` and `followd sim` alike.
//
//   app::GuiderParts parts = app::make_guider_parts(cfg);
//   guider::VisionWorker vision(cfg.guider, cfg.camera, parts.vision());
#include <memory>

#include "app/config.hpp"
#include "guider/vision_worker.hpp"
#include "redetect/detector.hpp"
#include "redetect/fixed_cost_model.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/redetector.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::app {

/// redetect::Redetector behind both guider ports it serves: the loss
/// decision with the target memory (LossJudge: fed on every tracked frame,
/// so the memory is frozen from confident ones) and the search
/// (Reacquirer). Borrows the re-detector; tests build one over fakes.
/// `rules`: the re-detector's (the colour bar and size range of a candidate
/// the servo keeps in view, pending_candidate()).
class RedetectorPorts final : public guider::LossJudge, public guider::Reacquirer {
 public:
  RedetectorPorts(redetect::Redetector& redetector, const redetect::RuleParams& rules)
      : rd_(redetector), rules_(rules) {}

  void start(const cv::Mat& image, const core::Box& box) override { rd_.start(image, box); }
  const char* judge(const cv::Mat& image, const track::TrackResult& r, core::Timestamp stamp,
                    double heading_px, double travel_m) override {
    const redetect::LossVerdict v =
        rd_.on_tracking(image, r, core::to_seconds(stamp.time_since_epoch()), heading_px, travel_m);
    return v.lost ? redetect::to_string(v.cause) : nullptr;
  }
  std::optional<core::Box> rescale_request() override { return rd_.take_rescale(); }
  void rescaled(const core::Box& box) override { rd_.rescaled(box); }
  std::optional<core::Box> search(const cv::Mat& image, double seconds_lost, double ego_px,
                                  double travel_m) override {
    std::optional<core::Box> found = rd_.search(image, seconds_lost, ego_px, travel_m);
    follow_candidate(image, found.has_value());
    // After a no_person loss the re-detector knows where the person's own
    // walk leads (Redetector::walk_gate): the search faces that place.
    aim_.reset();
    if (!found) {
      if (const auto walk = rd_.walk_gate(seconds_lost, ego_px)) aim_ = walk->center;
    }
    return found;
  }
  [[nodiscard]] core::Side search_side() const override { return rd_.search_side(); }
  /// The re-detector's candidate awaiting confirmation; else, on a pass
  /// that ran the people detector, the person it found (in the gate: its
  /// strips cover only the gate) of a plausible size whose colours are the
  /// target's by the colour tier's bar. The detector sees the returning
  /// person passes before the memory answers it well enough for rule 3
  /// (pillar: 0.43-0.58 against 0.64, colours 0.97-0.98 of the level) while
  /// the search turn swept it out of view.
  [[nodiscard]] std::optional<core::Point2> pending_candidate() const override { return candidate_; }
  /// After a no_person loss: the centre of the walk's gate, where the
  /// person's walk at the last presence hits leads now (the long walk, 171
  /// s: the constant search turn swept the person off the image as they came
  /// out from behind a pillar, turning with the prediction kept them in view).
  [[nodiscard]] std::optional<core::Point2> search_aim() const override { return aim_; }
  [[nodiscard]] bool confirming() const override { return rd_.pending_center().has_value(); }
  [[nodiscard]] double last_search_ms() const override { return rd_.last_pass().ms; }

 private:
  void follow_candidate(const cv::Mat& image, bool found);

  redetect::Redetector& rd_;
  redetect::RuleParams rules_;
  std::optional<core::Point2> candidate_;  ///< pending_candidate(), in the last searched frame
  std::optional<core::Point2> aim_;        ///< search_aim(), in the last searched frame
};

/// followd's re-detection as the daemon runs it: the HOG people detector,
/// the tracker's own filter as the appearance memory, the re-detector.
class Redetection {
 public:
  Redetection(const redetect::RedetectParams& params, track::KcfTracker& tracker)
      : hog_(params.detector, params.rules.max_size_ratio),
        appearance_(tracker),
        redetector_(params, hog_, appearance_),
        fixed_costs_(hog_, appearance_),
        ports_(redetector_, params.rules) {}
  /// With the camera and person height known, the search's size range
  /// widens with the time since the person was last seen (Redetector::set_depth_model).
  Redetection(const redetect::RedetectParams& params, track::KcfTracker& tracker,
              const redetect::DepthModel& depth)
      : Redetection(params, tracker) {
    redetector_.set_depth_model(depth);
  }
  Redetection(const Redetection&) = delete;
  Redetection& operator=(const Redetection&) = delete;

  [[nodiscard]] RedetectorPorts& ports() noexcept { return ports_; }
  [[nodiscard]] const redetect::Redetector& redetector() const noexcept { return redetector_; }
  /// Charges search passes by redetect::FixedCostModel instead of the wall
  /// clock, so a run's decisions do not depend on the machine's load (the
  /// simulator's default). Before the threads start.
  void use_fixed_cost_budget() noexcept { redetector_.set_cost_model(&fixed_costs_); }

 private:
  redetect::HogPeopleDetector hog_;
  redetect::KcfAppearance appearance_;
  redetect::Redetector redetector_;
  redetect::FixedCostModel fixed_costs_;
  RedetectorPorts ports_;
};

struct GuiderParts {
  std::unique_ptr<track::KcfTracker> tracker;        ///< followd's tracker (KCF + TCB mask + scale)
  std::unique_ptr<guider::PersonDetector> detector;  ///< HOG, for acquisition
  std::unique_ptr<Redetection> redetection;          ///< loss judge + re-acquirer over the tracker

  [[nodiscard]] guider::VisionParts vision() const {
    return {*tracker, detector.get(), &redetection->ports(), &redetection->ports()};
  }
  /// Runs tracker and detector once on a synthetic frame of `frame` size so
  /// that OpenCV's one-time set-up (about 300 ms on the first tracker init,
  /// measured) happens before the camera starts, not on the operator's
  /// first `start`, where the realtime pipeline would meet a target that
  /// moved on by ten frames. Leaves no target (the next start re-inits).
  void warm_up(cv::Size frame);
};

[[nodiscard]] GuiderParts make_guider_parts(const Config& cfg);

}  // namespace followd::app
