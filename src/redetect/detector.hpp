// SPDX-License-Identifier: Apache-2.0
#pragma once
// People detectors that propose re-detection candidates (method.md 2.2, the
// set Omega of paper section IV.A). The re-detector only sees this interface,
// so the HOG detector can be swapped for a faster or better one, and tests use
// fakes.
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

#include "core/geometry.hpp"
#include "redetect/params.hpp"

namespace followd::redetect {

struct Detection {
  core::Box box{};     ///< tight person box in frame pixels
  double score = 0.0;  ///< detector confidence (SVM margin for HOG); larger is surer
};

/// Where and at which size to look. A region lets one full pass be split into
/// several shorter ones across frames (the per-pass budget).
struct SearchRegion {
  cv::Rect roi;              ///< frame pixels; the part beyond the frame is its edge replicated
  double person_h_px = 0.0;  ///< expected person height, 0 when unknown
  /// Heights within [h / r, h x r] of person_h_px are looked for; 0: the
  /// detector's own range (its max_size_ratio). The re-detector's search
  /// widens it with the time since the person was last seen (a person may
  /// have walked away or nearer since); the presence check keeps the narrow one.
  double size_ratio = 0.0;
};

/// What a time estimate of detector calls is multiplied by each time a call
/// is skipped because the estimate did not fit the budget (wall clock only:
/// under a PassCostModel the estimate is exact). It only changes when a call
/// runs, so one slow call (the machine busy for a moment) would otherwise
/// keep the detector off for as long as the region stays as large.
inline constexpr double kSkippedCallDecay = 0.8;

class Detector {
 public:
  virtual ~Detector() = default;
  /// Replaces `out` with the people found in `region` of `frame` (BGR or gray).
  /// Boxes are in frame pixels, strongest first (ties by position), so the
  /// same frame always gives the same list: the re-detector probes them in
  /// this order until its budget ends. Allocates (OpenCV pyramid); never throws.
  virtual void detect(const cv::Mat& frame, const SearchRegion& region, std::vector<Detection>& out) = 0;
  /// What a detect() call on `region` has to scan, in a unit its time is
  /// about proportional to (HogPeopleDetector: pixels over its pyramid, the
  /// region resized for the person's height). The re-detector learns its
  /// time per unit: a time per region pixel learnt at one person height
  /// does not hold at another. Default: the region's area.
  [[nodiscard]] virtual double work(const SearchRegion& region) const {
    return static_cast<double>(region.roi.area());
  }
};

/// OpenCV's HOG + linear SVM people detector (getDefaultPeopleDetector, no
/// model file). The 64x128 window holds a person of about 96 px, so smaller
/// people are only found when the region is magnified: with an unknown size
/// the region is upscaled by `upscale`; with a known size (the memorised
/// target height) it is rescaled so that a person of 0.6x that height fills
/// the window and the pyramid is cut to the levels covering up to
/// `max_size_ratio`x (or the region's own size_ratio), which also shrinks
/// large people (fast).
class HogPeopleDetector final : public Detector {
 public:
  explicit HogPeopleDetector(const DetectorParams& params, double max_size_ratio = 1.6);
  void detect(const cv::Mat& frame, const SearchRegion& region, std::vector<Detection>& out) override;

  /// The magnification applied to a region and the pyramid levels used.
  struct Plan {
    double resize = 1.0;
    int levels = 1;
  };
  [[nodiscard]] Plan plan(const SearchRegion& region) const;
  /// The region's pixels, resized by plan(), summed over the plan's pyramid
  /// levels (level l holds 1 / scale_step^(2 l) of them).
  [[nodiscard]] double work(const SearchRegion& region) const override;

 private:
  DetectorParams params_;
  double max_size_ratio_;
  cv::HOGDescriptor hog_;
  cv::Mat gray_;
  cv::Mat scaled_;
  std::vector<cv::Rect> found_;
  std::vector<double> weights_;
  /// One pyramid level's scan (scan_pyramid()).
  struct Level {
    double scale = 1.0;
    cv::Mat image;
    std::vector<cv::Point> hits;
    std::vector<double> weights;
  };
  std::vector<Level> levels_;
  /// The multi-scale scan of `image` into found_ / weights_ (ungrouped),
  /// level by level in parallel, joined in level order.
  void scan_pyramid(const cv::Mat& image, int levels, double hit_threshold, cv::Size stride,
                    double scale_step);
};

/// The window rectangle HOG returns holds the person with a margin; this
/// shrinks it to the person (the proportions of OpenCV's peopledetect sample).
[[nodiscard]] core::Box person_box_from_window(const cv::Rect2d& window);

}  // namespace followd::redetect
