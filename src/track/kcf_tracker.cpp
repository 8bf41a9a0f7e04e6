// SPDX-License-Identifier: Apache-2.0
#include "track/kcf_tracker.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "track/sample.hpp"

namespace followd::track {
namespace {

// Running peak mean at (re)start: a typical peak of the first tracked frames
// (fHOG KCF responses settle around 0.4-0.7), so one low first frame is not
// taken as an occlusion.
constexpr double kInitialPeakMean = 0.5;

Kernel kernel_from(const TrackerParams& p) {
  Kernel k;
  k.type = p.kernel;
  k.sigma = p.kernel_sigma;
  k.poly_a = p.poly_a;
  k.poly_b = p.poly_b;
  return k;
}

FeatureConfig features_from(const TrackerParams& p) {
  FeatureConfig f;
  f.cell_px = static_cast<int>(p.cell_px);
  f.use_colour = p.use_colour;
  f.colour_weight = static_cast<float>(p.colour_weight);
  f.use_histogram = p.use_histogram;
  f.histogram_weight = static_cast<float>(p.histogram_weight);
  return f;
}

// A grid side near `v` (at least `lo`) that is even and a product of 2, 3
// and 5 only: cv::dft is several times slower on sides with a large prime
// factor (a 22-cell side is 2 x 11). The sample is resampled to the grid
// anyway, so the side only sets the cell size in image px.
int grid_side(double v, int lo) {
  const int n = std::max(static_cast<int>(std::lround(v / 2.0)) * 2, lo);
  const auto friendly = [](int m) { return m % 2 == 0 && cv::getOptimalDFTSize(m) == m; };
  for (int d = 0;; d += 2) {
    if (friendly(n + d)) return n + d;
    if (n - d >= lo && friendly(n - d)) return n - d;
  }
}

cv::Mat hann_window(cv::Size grid) {
  cv::Mat w;
  cv::createHanningWindow(w, grid, CV_32F);
  return w;
}

cv::Mat label_spectrum(const TrackerParams& p, cv::Size grid) {
  // Target size in cells is the grid over the padding (method.md 1.1).
  const double target_cells = std::sqrt(static_cast<double>(grid.area())) / p.padding;
  return gaussian_label_spectrum(grid, std::max(target_cells * p.output_sigma_factor, 0.5));
}

}  // namespace

FilterModel FilterModel::clone() const {
  FilterModel m;
  m.x_hat.reserve(x_hat.size());
  for (const auto& x : x_hat) m.x_hat.push_back(x.clone());
  m.alpha_hat = alpha_hat.clone();
  m.x_energy = x_energy;
  m.grid = grid;
  m.window_px = window_px;
  m.target_px = target_px;
  m.window = window.clone();
  m.mask = mask.clone();
  m.colour = colour.clone();
  return m;
}

struct KcfTracker::Scratch {
  cv::Mat bgr;
  cv::Mat patch;
  SampleScratch sample;
  std::vector<cv::Mat> feats;
  FhogScratch fhog;
  std::vector<cv::Mat> zf;
  cv::Mat kf;
  cv::Mat alphaf;
  CorrelationScratch corr;
  cv::Mat response;
  cv::Mat tmp;
};

KcfTracker::KcfTracker(const TrackerParams& params, std::string name)
    : params_(params),
      name_(std::move(name)),
      kernel_(kernel_from(params)),
      features_(features_from(params)),
      scratch_(std::make_unique<Scratch>()) {}

KcfTracker::~KcfTracker() = default;

bool KcfTracker::accept_frame(const cv::Mat& frame, cv::Mat& bgr) const {
  if (frame.empty() || frame.depth() != CV_8U || frame.cols < 8 || frame.rows < 8) return false;
  if (has_target_ && frame.size() != frame_size_) return false;
  switch (frame.channels()) {
    case 3:
      bgr = frame;
      return true;
    case 1:
      cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
      return true;
    case 4:
      cv::cvtColor(frame, bgr, cv::COLOR_BGRA2BGR);
      return true;
    default:
      return false;
  }
}

core::Box KcfTracker::current_box() const {
  const cv::Size2d t = target_px();
  return core::Box::from_center(center_, t.width, t.height);
}

cv::Size2d KcfTracker::window_at(double scale) const {
  return {base_target_px_.width * scale * params_.padding, base_target_px_.height * scale * params_.padding};
}

void KcfTracker::setup_geometry(const core::Box& box) {
  base_target_px_ = {std::max(box.w_px, params_.min_target_px), std::max(box.h_px, params_.min_target_px)};
  scale_ = 1.0;
  center_ = box.center();
  const cv::Size2d window = window_at(1.0);
  const double cell = static_cast<double>(params_.cell_px);
  const double area_cells = window.area() / (cell * cell);
  double f = 1.0;
  if (area_cells > static_cast<double>(params_.max_template_cells)) {
    f = std::sqrt(static_cast<double>(params_.max_template_cells) / area_cells);
  } else if (area_cells < static_cast<double>(params_.min_template_cells)) {
    f = std::sqrt(static_cast<double>(params_.min_template_cells) / area_cells);
  }
  grid_ = {grid_side(window.width / cell * f, 8), grid_side(window.height / cell * f, 8)};
  cos_window_ = hann_window(grid_);
  yf_ = label_spectrum(params_, grid_);
}

void KcfTracker::crop(const cv::Mat& bgr, core::Point2 center, cv::Size2d window_px, cv::Size grid,
                      Scratch& s) const {
  const int cell = features_.cell_px;
  sample_window(bgr, center, window_px, {grid.width * cell + 2, grid.height * cell + 2}, s.sample, s.patch);
}

// Colour model from the training patch: foreground = the target box weighted
// by the screening mask (so a target filling part of its box, or the
// person-shaped prior, keeps background out of it), background = the window
// outside the box.
void KcfTracker::learn_colour(const cv::Mat& patch, double rate) {
  if (!features_.use_histogram) return;
  const int cell = features_.cell_px;
  const cv::Rect inner_rect(1, 1, grid_.width * cell, grid_.height * cell);
  const cv::Mat inner = patch(inner_rect);
  cv::Mat fg;
  cv::resize(model_.mask, fg, inner.size(), 0.0, 0.0, cv::INTER_LINEAR);
  const double lo = params_.use_tcb_mask ? params_.mask_floor : 0.0;
  fg.convertTo(fg, CV_32F, 1.0 / std::max(1.0 - lo, 1e-6), -lo / std::max(1.0 - lo, 1e-6));
  const cv::Size box(static_cast<int>(std::lround(inner.cols / params_.padding)),
                     static_cast<int>(std::lround(inner.rows / params_.padding)));
  const cv::Rect target((inner.cols - box.width) / 2, (inner.rows - box.height) / 2, box.width, box.height);
  cv::Mat in_box = cv::Mat::zeros(inner.size(), CV_32F);
  in_box(target).setTo(1.0F);
  cv::Mat bg = 1.0F - in_box;
  fg = fg.mul(in_box);
  model_.colour.learn(inner, fg, bg, rate);
}

KcfTracker::Detection KcfTracker::detect_at(const FilterModel& m, const cv::Mat& bgr, core::Point2 center,
                                            cv::Size2d window_px, Scratch& s) const {
  crop(bgr, center, window_px, m.grid, s);
  extract_features(s.patch, m.grid, features_, m.colour, s.feats, s.fhog);
  windowed_spectra(s.feats, m.window, s.zf, s.tmp);
  const double zz = spectral_energy(s.zf);
  kernel_correlation(kernel_, m.x_hat, m.x_energy, s.zf, zz, s.kf, s.corr);
  response_map(m.alpha_hat, s.kf, s.response, s.tmp);
  Detection d;
  d.peak = find_peak(s.response, static_cast<int>(params_.psr_exclusion_cells));
  // Cells -> image px at this sample's resolution.
  d.peak.dx_cells *= window_px.width / m.grid.width;
  d.peak.dy_cells *= window_px.height / m.grid.height;
  return d;
}

// Blends the sample at the current box into the filter with `rate` and into
// the colour model with `colour_rate` (1 = replace).
void KcfTracker::train(const cv::Mat& bgr, double rate, double colour_rate) {
  const bool first = rate >= 1.0;
  Scratch& s = *scratch_;
  const cv::Size2d window = window_at(scale_);
  crop(bgr, center_, window, grid_, s);
  learn_colour(s.patch, colour_rate);
  extract_features(s.patch, grid_, features_, model_.colour, s.feats, s.fhog);
  windowed_spectra(s.feats, model_.window, s.zf, s.tmp);
  const double xx = spectral_energy(s.zf);
  kernel_correlation(kernel_, s.zf, xx, s.zf, xx, s.kf, s.corr);
  train_alpha(yf_, s.kf, params_.lambda, s.alphaf);
  if (first || !model_.valid()) {
    model_.x_hat.resize(s.zf.size());
    for (std::size_t c = 0; c < s.zf.size(); ++c) s.zf[c].copyTo(model_.x_hat[c]);
    s.alphaf.copyTo(model_.alpha_hat);
  } else {
    for (std::size_t c = 0; c < s.zf.size(); ++c) {
      cv::addWeighted(model_.x_hat[c], 1.0 - rate, s.zf[c], rate, 0.0, model_.x_hat[c]);
    }
    cv::addWeighted(model_.alpha_hat, 1.0 - rate, s.alphaf, rate, 0.0, model_.alpha_hat);
  }
  model_.x_energy = spectral_energy(model_.x_hat);
  if (params_.use_tcb_mask && params_.tcb_extract) update_mask(s.patch);
  model_.grid = grid_;
  model_.window_px = window;
  model_.target_px = target_px();
}

void KcfTracker::reset_mask() {
  stability_.reset();
  frames_since_extract_ = 0;
  const cv::Size work = work_size();
  band_ = prior_band(work, {work.width / params_.padding, work.height / params_.padding});
  model_.mask = params_.use_tcb_mask
                    ? render_mask(band_, work, grid_, params_.mask_floor, params_.tcb.smooth_units)
                    : cv::Mat::ones(grid_, CV_32F);
  model_.window = cos_window_.mul(model_.mask);
}

// Stability map of the new training sample, then the TCB: a full extraction
// every reextract_frames, the per-frame normal update in between (1.3).
void KcfTracker::update_mask(const cv::Mat& patch) {
  const int cell = features_.cell_px;
  const cv::Mat inner = patch(cv::Rect(1, 1, grid_.width * cell, grid_.height * cell));
  cv::Mat lab;
  cv::Mat small;
  cv::resize(inner, small, work_size(), 0.0, 0.0, cv::INTER_AREA);
  small.convertTo(small, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(small, lab, cv::COLOR_BGR2Lab);
  stability_.push(lab, params_.tcb);
  const cv::Size work = work_size();
  const cv::Size2d target(work.width / params_.padding, work.height / params_.padding);
  ++frames_since_extract_;
  if (frames_since_extract_ >= params_.tcb.reextract_frames &&
      stability_.frames() >= static_cast<std::size_t>(params_.tcb.history_frames)) {
    frames_since_extract_ = 0;
    ContourBand extracted;
    if (extract_band(stability_.map(), target, params_.tcb, extracted)) band_ = extracted;
  } else if (!band_.from_prior) {
    update_band(stability_.map(), params_.tcb, band_);
  }
  model_.mask = render_mask(band_, work, grid_, params_.mask_floor, params_.tcb.smooth_units);
  model_.window = cos_window_.mul(model_.mask);
}

bool KcfTracker::init(const cv::Mat& frame, const core::Box& box) {
  has_target_ = false;
  try {
    cv::Mat& bgr = scratch_->bgr;
    if (!accept_frame(frame, bgr) || !box.valid()) return false;
    const core::Box image{0.0, 0.0, static_cast<double>(frame.cols), static_cast<double>(frame.rows)};
    // The box must overlap the image; it may cross the border.
    if (box.right_px() <= 0.0 || box.bottom_px() <= 0.0 || box.x_px >= image.w_px || box.y_px >= image.h_px) {
      return false;
    }
    frame_size_ = frame.size();
    setup_geometry(box);
    model_ = FilterModel{};
    reset_mask();
    train(bgr, 1.0, 1.0);
    start_tracking(bgr);
    return true;
  } catch (const cv::Exception&) {
    has_target_ = false;
    return false;
  }
}

void KcfTracker::restart_scale(const cv::Mat& bgr) {
  if (!params_.use_scale) return;
  scale_filter_.init(bgr, center_, target_px(), scale_config());
  scale_frames_ = 0.0;
}

void KcfTracker::start_tracking(const cv::Mat& bgr) {
  restart_scale(bgr);
  has_target_ = true;
  peak_mean_ = kInitialPeakMean;
  motion_px_ = {};
  camera_shift_px_ = {};
  last_ = TrackResult{current_box(), 1.0, 0.0, false};
}

ScaleFilterConfig KcfTracker::scale_config() const {
  ScaleFilterConfig c;
  c.scales = static_cast<int>(params_.num_scales);
  c.step = params_.scale_step;
  c.sigma_factor = params_.scale_sigma_factor;
  c.lambda = params_.scale_lambda;
  c.max_model_area = params_.scale_model_area;
  c.guard = params_.scale_guard;
  c.width_share = params_.scale_width_share;
  return c;
}

TrackResult KcfTracker::update(const cv::Mat& frame) {
  TrackResult lost = last_;
  lost.lost = true;
  lost.peak = 0.0;
  lost.psr = 0.0;
  // The camera's own motion moved the target with the scene: search where
  // it went (the pan's start, or a turn, outruns any learnt image motion).
  const core::Point2 shift = camera_shift_px_;
  camera_shift_px_ = {};
  if (!has_target_) return lost;
  if (params_.ego_shift) {
    center_ = inside_frame(center_.x_px + shift.x_px, center_.y_px + shift.y_px);
  }
  try {
    Scratch& s = *scratch_;
    if (!accept_frame(frame, s.bgr)) return lost;
    const cv::Size2d window = window_at(scale_);
    const core::Point2 predicted = predicted_center(window);
    Detection d = detect_at(model_, s.bgr, predicted, window, s);
    core::Point2 sample_center = predicted;
    bool jumped = false;
    if (looks_lost(d.peak) && params_.weak_search_shift > 0.0) {
      // The target may have jumped out of the window (a camera jerk): look in
      // the 8 neighbouring windows and move only to one confident enough to
      // be learnt from at the full rate, the strongest of them (a merely
      // "not lost" neighbour is often background that resembles the target).
      const double sx = params_.weak_search_shift * window.width;
      const double sy = params_.weak_search_shift * window.height;
      bool found = false;
      Detection best;
      core::Point2 best_center;
      for (int iy = -1; iy <= 1; ++iy) {
        for (int ix = -1; ix <= 1; ++ix) {
          if (ix == 0 && iy == 0) continue;
          const core::Point2 c{predicted.x_px + ix * sx, predicted.y_px + iy * sy};
          const Detection cand = detect_at(model_, s.bgr, c, window, s);
          if (trust_of(cand.peak) >= 1.0 && (!found || cand.peak.value > best.peak.value)) {
            found = true;
            best = cand;
            best_center = c;
          }
        }
      }
      if (found) {
        d = best;
        sample_center = best_center;
        jumped = true;
      }
    }
    const Peak& p = d.peak;
    const core::Point2 previous = center_;
    center_ = inside_frame(sample_center.x_px + p.dx_cells, sample_center.y_px + p.dy_cells);
    if (params_.use_scale) {
      // The scale filter at the new position (1.4).
      scale_filter_.observe(s.bgr, center_, target_px());
      const double factor = scale_filter_.estimate(target_px());
      scale_ *= 1.0 + params_.scale_learning * (factor - 1.0);
      // Keep the target between the minimum size and twice the frame.
      const double min_scale =
          params_.min_target_px / std::min(base_target_px_.width, base_target_px_.height);
      const double max_scale = 2.0 * std::max(frame_size_.width, frame_size_.height) /
                               std::max(base_target_px_.width, base_target_px_.height);
      scale_ = std::clamp(scale_, min_scale, std::max(min_scale, max_scale));
    }
    TrackResult r;
    r.box = current_box();
    r.peak = p.value;
    r.psr = p.psr;
    // Absolute thresholds catch a flat response; the ratio to the running
    // mean of confident peaks catches a sudden drop (occlusion) on targets
    // whose peaks are low anyway.
    r.lost = looks_lost(p);
    const double trust = trust_of(p);
    // A jump to a shifted window is a jerk, not a steady motion.
    learn_motion({center_.x_px - previous.x_px, center_.y_px - previous.y_px},
                 r.lost || jumped ? 0.0 : trust);
    if (trust > 0.0 && !r.lost) {
      train(s.bgr, params_.learning_rate * trust, params_.histogram_learning_rate * trust);
      if (params_.use_scale) {
        // Same frame and centre as the estimate: only the size changed.
        // A running mean of the frames until it holds 1 / scale_learning_rate
        // of them, then exponential forgetting: the start frame does not
        // keep the weight (1 - rate)^k it would have with the fixed rate.
        scale_frames_ += trust;
        const double rate = trust * std::max(params_.scale_learning_rate, 1.0 / (1.0 + scale_frames_));
        scale_filter_.learn(target_px(), rate);
      }
      peak_mean_ += params_.peak_mean_rate * (p.value - peak_mean_);
    }
    last_ = r;
    return r;
  } catch (const cv::Exception&) {
    return lost;
  }
}

void KcfTracker::camera_moved(core::Point2 scene_shift_px) {
  camera_shift_px_.x_px += scene_shift_px.x_px;
  camera_shift_px_.y_px += scene_shift_px.y_px;
}

core::Point2 KcfTracker::predicted_center(cv::Size2d window_px) const {
  if (params_.motion_gain <= 0.0) return center_;
  const auto offset = [&](double motion, double side) {
    const double cap = params_.motion_cap * side;
    return std::clamp(params_.motion_gain * motion, -cap, cap);
  };
  return inside_frame(center_.x_px + offset(motion_px_.x_px, window_px.width),
                      center_.y_px + offset(motion_px_.y_px, window_px.height));
}

core::Point2 KcfTracker::inside_frame(double x_px, double y_px) const {
  return {std::clamp(x_px, 0.0, static_cast<double>(frame_size_.width)),
          std::clamp(y_px, 0.0, static_cast<double>(frame_size_.height))};
}

// A frame not trusted for learning (a stop, an occlusion, the target leaving)
// forgets the motion: a window carried on by an old motion would sample the
// background where the target went and keep it there.
void KcfTracker::learn_motion(core::Point2 moved_px, double trust) {
  if (!(trust > 0.0)) {
    motion_px_ = {};
    return;
  }
  const double rate = params_.motion_rate * trust;
  motion_px_.x_px += rate * (moved_px.x_px - motion_px_.x_px);
  motion_px_.y_px += rate * (moved_px.y_px - motion_px_.y_px);
}

// Adaptive learning rate: no update on low confidence, the full rate when
// both PSR and peak ratio are high, linear in between.
double KcfTracker::trust_of(const Peak& p) const {
  const auto ramp = [](double v, double lo, double hi) {
    return hi > lo ? std::clamp((v - lo) / (hi - lo), 0.0, 1.0) : (v >= lo ? 1.0 : 0.0);
  };
  const double ratio = p.value / std::max(peak_mean_, 1e-6);
  return std::min(ramp(p.psr, params_.psr_update_min, params_.psr_full_update),
                  ramp(ratio, params_.peak_ratio_update_min, params_.peak_ratio_full_update));
}

bool KcfTracker::looks_lost(const Peak& p) const {
  return p.psr < params_.psr_lost || p.value < params_.peak_lost ||
         p.value / std::max(peak_mean_, 1e-6) < params_.peak_ratio_lost;
}

FilterModel KcfTracker::model() const { return model_.clone(); }

cv::Mat KcfTracker::mask() const { return model_.mask.clone(); }

KcfTracker::Probe KcfTracker::probe(const FilterModel& m, const cv::Mat& frame, core::Point2 center,
                                    double target_h_px) const {
  Probe out;
  try {
    if (!m.valid() || static_cast<int>(m.x_hat.size()) != features_.channels() || !(target_h_px > 0.0) ||
        !std::isfinite(target_h_px) || m.target_px.height <= 0.0 || !std::isfinite(center.x_px) ||
        !std::isfinite(center.y_px)) {
      return out;
    }
    Scratch s;
    if (frame.empty() || frame.depth() != CV_8U) return out;
    if (frame.channels() == 3) {
      s.bgr = frame;
    } else if (frame.channels() == 1) {
      cv::cvtColor(frame, s.bgr, cv::COLOR_GRAY2BGR);
    } else {
      return out;
    }
    const double f = target_h_px / m.target_px.height;
    const Detection d = detect_at(m, s.bgr, center, {m.window_px.width * f, m.window_px.height * f}, s);
    out.peak = d.peak.value;
    out.psr = d.peak.psr;
    out.offset_px = {d.peak.dx_cells, d.peak.dy_cells};
  } catch (const cv::Exception&) {
    out = Probe{};
  }
  return out;
}

bool KcfTracker::rescale(const cv::Mat& frame, const core::Box& box) {
  try {
    cv::Mat bgr;
    if (!has_target_ || !box.valid() || base_target_px_.height <= 0.0 || !accept_frame(frame, bgr))
      return false;
    center_ = box.center();
    scale_ = box.h_px / base_target_px_.height;
    // The filter learnt the target at the old size in its window: at the new
    // window it sees the target smaller or larger than it learnt, answers
    // weakly (a 1.25x resize halved the peak) and drifts. Retrain it here;
    // the colour model keeps its history (colours do not change with size).
    train(bgr, 1.0, params_.histogram_learning_rate);
    restart_scale(bgr);
    motion_px_ = {};  // the centre was moved to the detector's box: no motion of the target
    last_.box = current_box();
    return true;
  } catch (const cv::Exception&) {
    return false;
  }
}

bool KcfTracker::resume(const cv::Mat& frame, const core::Box& box, const FilterModel& m) {
  try {
    if (!m.valid() || !box.valid() || m.target_px.height <= 0.0 ||
        static_cast<int>(m.x_hat.size()) != features_.channels()) {
      return false;
    }
    cv::Mat bgr;
    const bool had = has_target_;
    has_target_ = false;  // accept any frame size on resume
    if (!accept_frame(frame, bgr)) {
      has_target_ = had;
      return false;
    }
    frame_size_ = frame.size();
    model_ = m.clone();
    grid_ = m.grid;
    stability_.reset();
    frames_since_extract_ = 0;
    base_target_px_ = m.target_px;
    scale_ = box.h_px / m.target_px.height;
    center_ = box.center();
    cos_window_ = hann_window(grid_);
    yf_ = label_spectrum(params_, grid_);
    start_tracking(bgr);
    return true;
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace followd::track
