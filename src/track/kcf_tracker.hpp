// SPDX-License-Identifier: Apache-2.0
#pragma once
// followd's tracker (method.md 1): KCF on fHOG + Lab features whose window is
// multiplied by the TCB screening mask, with a parabola-fit scale estimate.
// The ablations `followd-notcb` / `followd-noscale` are this class with
// use_tcb_mask / use_scale switched off.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "track/correlation.hpp"
#include "track/features.hpp"
#include "track/params.hpp"
#include "track/scale_filter.hpp"
#include "track/tcb.hpp"
#include "track/tracker.hpp"

namespace followd::track {

/// A trained filter, self-contained: enough to evaluate it on any frame.
/// Copies are deep (model() clones), so a snapshot never changes afterwards.
struct FilterModel {
  std::vector<cv::Mat> x_hat;  ///< model feature spectra, one CV_32FC2 per channel
  cv::Mat alpha_hat;           ///< dual coefficients spectrum, CV_32FC2
  double x_energy = 0.0;       ///< |x|^2 of the model features
  cv::Size grid{};             ///< feature grid (cells)
  cv::Size2d window_px{};      ///< sample window size in image px at training
  cv::Size2d target_px{};      ///< target size in image px at training
  cv::Mat window;              ///< cosine window .* mask used in training (grid, CV_32F)
  cv::Mat mask;                ///< screening mask m_p (grid, CV_32F; all ones without TCB)
  ColourHistogram colour;      ///< target/background colour model of the histogram channel
  [[nodiscard]] bool valid() const noexcept { return !alpha_hat.empty() && !x_hat.empty(); }
  [[nodiscard]] FilterModel clone() const;
};

class KcfTracker final : public Tracker {
 public:
  struct Probe {
    double peak = 0.0;
    double psr = 0.0;
    core::Point2 offset_px{};  ///< response peak offset from `center`, image px
  };

  explicit KcfTracker(const TrackerParams& params, std::string name = "followd");
  ~KcfTracker() override;
  KcfTracker(const KcfTracker&) = delete;
  KcfTracker& operator=(const KcfTracker&) = delete;

  bool init(const cv::Mat& frame, const core::Box& box) override;
  TrackResult update(const cv::Mat& frame) override;
  /// Kept for the next update() (ego_shift): its window moves with the scene.
  void camera_moved(core::Point2 scene_shift_px) override;
  /// The window follows the new size; the filter is retrained and the scale
  /// filter restarted at it, the colour model is kept.
  bool rescale(const cv::Mat& frame, const core::Box& box) override;
  [[nodiscard]] std::string name() const override { return name_; }

  /// Snapshot of the current model (for the re-detection memory).
  [[nodiscard]] FilterModel model() const;
  /// Evaluates `m` on a sample of `frame` centred at `center`, the window
  /// scaled so that the model's target is `target_h_px` tall (method.md 2.2,
  /// eq. 25-27). Const, thread-compatible, never throws.
  [[nodiscard]] Probe probe(const FilterModel& m, const cv::Mat& frame, core::Point2 center,
                            double target_h_px) const;
  /// Resumes tracking at `box` with model `m` restored (after re-detection).
  bool resume(const cv::Mat& frame, const core::Box& box, const FilterModel& m);

  /// The current screening mask m_p on the feature grid (empty before init).
  [[nodiscard]] cv::Mat mask() const override;
  [[nodiscard]] const TrackerParams& params() const noexcept { return params_; }

 private:
  struct Scratch;
  struct Detection {
    Peak peak;
  };

  /// The per-frame lost rule on a response peak (absolute PSR and peak, and
  /// the peak against its running mean).
  [[nodiscard]] bool looks_lost(const Peak& p) const;
  /// Learning-rate factor in [0, 1] for a frame with this response peak.
  [[nodiscard]] double trust_of(const Peak& p) const;
  [[nodiscard]] bool accept_frame(const cv::Mat& frame, cv::Mat& bgr) const;
  [[nodiscard]] core::Box current_box() const;
  /// Where the target is expected in the next frame: the last centre moved by
  /// the damped, capped motion (motion_gain), inside the frame.
  [[nodiscard]] core::Point2 predicted_center(cv::Size2d window_px) const;
  /// (x, y) clamped into the frame: where a window centre may go.
  [[nodiscard]] core::Point2 inside_frame(double x_px, double y_px) const;
  /// Learns the centre's per-frame motion from this frame's move (trusted
  /// frames only; anything else forgets it).
  void learn_motion(core::Point2 moved_px, double trust);
  [[nodiscard]] cv::Size2d window_at(double scale) const;
  Detection detect_at(const FilterModel& m, const cv::Mat& bgr, core::Point2 center, cv::Size2d window_px,
                      Scratch& s) const;
  void crop(const cv::Mat& bgr, core::Point2 center, cv::Size2d window_px, cv::Size grid, Scratch& s) const;
  void learn_colour(const cv::Mat& patch, double rate);
  void train(const cv::Mat& bgr, double rate, double colour_rate);
  void setup_geometry(const core::Box& box);
  void reset_mask();
  void update_mask(const cv::Mat& patch);
  [[nodiscard]] cv::Size work_size() const { return {grid_.width * 2, grid_.height * 2}; }
  [[nodiscard]] cv::Size2d target_px() const {
    return {base_target_px_.width * scale_, base_target_px_.height * scale_};
  }
  [[nodiscard]] ScaleFilterConfig scale_config() const;
  /// The scale filter (re)started on the current box of `bgr` (when use_scale).
  void restart_scale(const cv::Mat& bgr);
  /// The end of init() / resume(): the scale filter restarted, the peak mean
  /// and the last result those of a fresh start on the current box.
  void start_tracking(const cv::Mat& bgr);

  TrackerParams params_;
  std::string name_;
  Kernel kernel_;
  FeatureConfig features_;

  bool has_target_ = false;
  cv::Size frame_size_{};
  core::Point2 center_{};
  core::Point2 motion_px_{};  ///< smoothed per-frame motion of the centre, image px (ego_shift: in the scene)
  core::Point2 camera_shift_px_{};  ///< the scene's shift by the camera since the last update (camera_moved)
  cv::Size2d base_target_px_{};     ///< target size at init (scale 1)
  double scale_ = 1.0;
  double peak_mean_ = 1.0;  ///< running mean of the peaks of confident frames
  ScaleFilter scale_filter_;
  double scale_frames_ = 0.0;  ///< confidence-weighted frames the scale filter has learnt since its start
  StabilityMap stability_;
  ContourBand band_;
  std::int64_t frames_since_extract_ = 0;
  cv::Size grid_{};
  cv::Mat yf_;
  cv::Mat cos_window_;
  FilterModel model_;
  std::unique_ptr<Scratch> scratch_;
  TrackResult last_{};
};

}  // namespace followd::track
