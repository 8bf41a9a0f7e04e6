// SPDX-License-Identifier: Apache-2.0
#pragma once
// Test doubles for the re-detector: a synthetic scene of textured figures, an
// oracle people detector that returns the figures inside a region, an
// image-template (normalised cross-correlation) tracker that is its own
// Appearance memory, and a rig holding a re-detector on them. NCC stands in
// for the correlation filter: both give a response peak near 1 on the
// memorised target and low on other textures.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "redetect/appearance.hpp"
#include "redetect/detector.hpp"
#include "redetect/params.hpp"
#include "redetect/redetector.hpp"
#include "track/tracker.hpp"

namespace followd::redetect::testing {

/// Redetector parameters for the NCC fake tracker's response scale.
inline RedetectParams ncc_params() {
  RedetectParams p;
  // Normalised cross-correlation peaks near 1 on the target and rarely above
  // 0.4 on an unrelated texture; the KCF defaults are for KCF's response scale.
  p.loss.min_peak = 0.5;
  p.loss.confident_peak = 0.8;
  p.loss.min_psr = 3.0;
  p.loss.confident_psr = 4.0;
  p.rules.accept_threshold = 0.6;
  // A budget no pass reaches: what a pass probes must not depend on the
  // machine's load (the search is budget-adaptive), so every pass covers
  // the whole gate here; the one-probe-budget tests set their own.
  p.detector.budget_ms = 1000.0;
  return p;
}

/// A figure `w x h` px covered in random grey blocks (seeded: one texture per person).
inline cv::Mat textured_figure(int w, int h, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat small(h / 6 + 1, w / 6 + 1, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::Mat fig;
  cv::resize(small, fig, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  return fig;
}

/// A person in clothes: a shirt (upper half) and trousers (lower half) of
/// the given BGR colours, shaded by a seeded random block pattern (the
/// luminance texture the NCC fake, like the filter, answers to).
inline cv::Mat dressed_figure(int w, int h, unsigned seed, cv::Vec3b shirt, cv::Vec3b trousers) {
  cv::RNG rng(seed);
  // Fine blocks: any large part of a cloth has the cloth's colour signature.
  cv::Mat small(h / 2 + 1, w / 2 + 1, CV_32F);
  rng.fill(small, cv::RNG::UNIFORM, 0.5, 1.0);
  cv::Mat shade;
  cv::resize(small, shade, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  cv::Mat fig(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r) {
    const cv::Vec3b& cloth = r < h / 2 ? shirt : trousers;
    for (int c = 0; c < w; ++c) {
      const float k = shade.at<float>(r, c);
      for (int ch = 0; ch < 3; ++ch) fig.at<cv::Vec3b>(r, c)[ch] = cv::saturate_cast<uchar>(k * cloth[ch]);
    }
  }
  return fig;
}

struct Figure {
  cv::Mat texture;
  core::Point2 center;  ///< may lie outside the frame
  [[nodiscard]] core::Box box() const { return core::Box::from_center(center, texture.cols, texture.rows); }
};

/// A static noise background with figures pasted on (clipped at the borders).
class Scene {
 public:
  Scene(int width, int height, unsigned seed) {
    cv::RNG rng(seed);
    cv::Mat small(height / 8, width / 8, CV_8UC3);
    rng.fill(small, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(200));
    cv::resize(small, background_, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  }
  [[nodiscard]] cv::Mat render(const std::vector<Figure>& figures) const {
    cv::Mat frame = background_.clone();
    const cv::Rect image(0, 0, frame.cols, frame.rows);
    for (const auto& f : figures) {
      const auto b = f.box();
      const cv::Rect r(static_cast<int>(std::lround(b.x_px)), static_cast<int>(std::lround(b.y_px)),
                       f.texture.cols, f.texture.rows);
      const cv::Rect vis = r & image;
      if (vis.empty()) continue;
      f.texture(vis - r.tl()).copyTo(frame(vis));
    }
    return frame;
  }

 private:
  cv::Mat background_;
};

/// Returns the figures whose box lies fully inside the region (a perfect detector).
class OracleDetector final : public Detector {
 public:
  std::vector<Figure> visible;  ///< set by the test each frame
  int calls = 0;
  void detect(const cv::Mat&, const SearchRegion& region, std::vector<Detection>& out) override {
    ++calls;
    out.clear();
    for (const auto& f : visible) {
      const auto b = f.box();
      const cv::Rect2d r(b.x_px, b.y_px, b.w_px, b.h_px);
      if ((r & cv::Rect2d(region.roi)) == r) out.push_back({b, 1.0});
    }
  }
};

/// Template tracker + memory. The model is the target patch (gray, float).
class NccTracker final : public track::Tracker, public Appearance {
 public:
  bool init(const cv::Mat& frame, const core::Box& box) override {
    if (!box.valid()) return false;
    box_ = box;
    model_ = cut(frame, box);
    return true;
  }
  track::TrackResult update(const cv::Mat& frame) override {
    const Probe p = probe_model(model_, model_h_, frame, box_.center(), box_.h_px);
    box_.x_px += p.offset_px.x_px;
    box_.y_px += p.offset_px.y_px;
    return {box_, p.peak, p.psr, false};
  }
  [[nodiscard]] std::string name() const override { return "ncc-fake"; }

  void store(std::size_t slot, const cv::Mat&, const core::Box&) override {
    slots_.at(slot) = model_.clone();
    slot_h_.at(slot) = model_h_;
    ++stores;
  }
  void freeze(std::size_t slot) override {
    frozen_ = slots_.at(slot);
    frozen_h_ = slot_h_.at(slot);
    frozen_slot = slot;
  }
  [[nodiscard]] Probe probe(const cv::Mat& frame, core::Point2 center, double target_h_px) const override {
    return probe_model(frozen_, frozen_h_, frame, center, target_h_px);
  }
  [[nodiscard]] Probe probe_snapshot(std::size_t slot, const cv::Mat& frame, core::Point2 center,
                                     double target_h_px) const override {
    return probe_model(slots_.at(slot), slot_h_.at(slot), frame, center, target_h_px);
  }
  bool resume(const cv::Mat&, const core::Box& box) override {
    box_ = box;
    model_ = frozen_.clone();
    model_h_ = frozen_h_;
    ++resumes;
    return true;
  }
  bool relearn(const cv::Mat& frame, const core::Box& box) override {
    model_ = cut(frame, box);
    ++relearns;
    return true;
  }
  /// Lets a test make the live model drift (as a real tracker's does).
  void replace_model(const cv::Mat& frame, const core::Box& box) { model_ = cut(frame, box); }

  int stores = 0;
  int resumes = 0;
  int relearns = 0;
  std::size_t frozen_slot = 99;

 private:
  cv::Mat cut(const cv::Mat& frame, const core::Box& box) {
    model_h_ = box.h_px;
    return window(frame, box.center(), box.w_px, box.h_px).clone();
  }
  static cv::Mat window(const cv::Mat& frame, core::Point2 c, double w, double h) {
    cv::Mat gray;
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    const int pad = static_cast<int>(std::max(w, h)) * 2;
    cv::Mat padded;
    cv::copyMakeBorder(gray, padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
    const cv::Rect r(static_cast<int>(std::lround(c.x_px - w / 2)) + pad,
                     static_cast<int>(std::lround(c.y_px - h / 2)) + pad, static_cast<int>(std::lround(w)),
                     static_cast<int>(std::lround(h)));
    const cv::Rect clipped = r & cv::Rect(0, 0, padded.cols, padded.rows);
    cv::Mat out(r.size(), CV_8U, cv::Scalar(0));
    if (!clipped.empty()) padded(clipped).copyTo(out(clipped - r.tl()));
    return out;
  }
  static Probe probe_model(const cv::Mat& model, double model_h, const cv::Mat& frame, core::Point2 center,
                           double target_h) {
    if (model.empty()) return {};
    const double s = target_h / model_h;
    cv::Mat tmpl;
    cv::resize(model, tmpl, cv::Size(), s, s, cv::INTER_LINEAR);
    // Search window 2.5x the target, like the correlation filter's padding.
    const cv::Mat win = window(frame, center, 2.5 * tmpl.cols, 2.5 * tmpl.rows);
    cv::Mat response;
    cv::matchTemplate(win, tmpl, response, cv::TM_CCOEFF_NORMED);
    double max_v = 0;
    cv::Point max_at;
    cv::minMaxLoc(response, nullptr, &max_v, nullptr, &max_at);
    // PSR: peak against the response outside an 11x11 zone around it.
    cv::Mat mask(response.size(), CV_8U, cv::Scalar(255));
    cv::rectangle(mask, cv::Rect(max_at.x - 5, max_at.y - 5, 11, 11), cv::Scalar(0), cv::FILLED);
    cv::Scalar mean, stddev;
    cv::meanStdDev(response, mean, stddev, mask);
    const double psr = (max_v - mean[0]) / std::max(stddev[0], 1e-6);
    const double cx = (response.cols - 1) / 2.0;
    const double cy = (response.rows - 1) / 2.0;
    return {std::isfinite(max_v) ? max_v : 0.0, psr, {max_at.x - cx, max_at.y - cy}};
  }

  core::Box box_{};
  cv::Mat model_;
  double model_h_ = 1.0;
  std::array<cv::Mat, kSlots + 1> slots_{};
  std::array<double, kSlots + 1> slot_h_{};
  cv::Mat frozen_;
  double frozen_h_ = 1.0;
};

/// The NCC fake's memory, with the reference snapshot's PSR scaled by
/// `reference_psr_scale` once set (from the loss on, say): a returning target
/// the reference answers as high as while it was tracked, but less sharply.
class DullReference final : public Appearance {
 public:
  explicit DullReference(NccTracker& memory) : memory_(memory) {}
  void store(std::size_t slot, const cv::Mat& frame, const core::Box& box) override {
    memory_.store(slot, frame, box);
  }
  void freeze(std::size_t slot) override { memory_.freeze(slot); }
  [[nodiscard]] Probe probe(const cv::Mat& frame, core::Point2 center, double target_h_px) const override {
    return memory_.probe(frame, center, target_h_px);
  }
  [[nodiscard]] Probe probe_snapshot(std::size_t slot, const cv::Mat& frame, core::Point2 center,
                                     double target_h_px) const override {
    Probe p = memory_.probe_snapshot(slot, frame, center, target_h_px);
    if (slot == kReference) p.psr *= reference_psr_scale;
    return p;
  }
  bool resume(const cv::Mat& frame, const core::Box& box) override { return memory_.resume(frame, box); }
  bool relearn(const cv::Mat& frame, const core::Box& box) override { return memory_.relearn(frame, box); }

  double reference_psr_scale = 1.0;

 private:
  NccTracker& memory_;
};

/// Charges nothing: every pass covers the whole gate whatever the machine's
/// load (a sanitizer build runs the NCC fake many times slower, and a pass
/// planned on the clock would then probe less).
class NoCost final : public PassCostModel {
 public:
  [[nodiscard]] double probe_ms() const override { return 0.0; }
  [[nodiscard]] double detect_ms(const SearchRegion&) const override { return 0.0; }
};

/// A re-detector with `params` on the NCC fake and the oracle detector,
/// planning its passes on the zero cost model (a test of the budget itself
/// sets its own model, or nullptr for the clock).
struct Rig {
  explicit Rig(const RedetectParams& params) : rd(params, detector, tracker) { rd.set_cost_model(&no_cost); }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  /// A new target `box` on `frame` for the tracker and the re-detector.
  bool start(const cv::Mat& frame, const core::Box& box) {
    if (!tracker.init(frame, box)) return false;
    rd.start(frame, box);
    return true;
  }
  /// One tracked frame (`now_s`: with it the presence check runs too).
  LossVerdict track(const cv::Mat& frame, std::optional<double> now_s = std::nullopt) {
    return rd.on_tracking(frame, tracker.update(frame), now_s);
  }

  NccTracker tracker;
  OracleDetector detector;
  NoCost no_cost;
  Redetector rd;
};

}  // namespace followd::redetect::testing
