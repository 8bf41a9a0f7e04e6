// SPDX-License-Identifier: Apache-2.0
#pragma once
// Tracker parameters (method.md section 1). Defaults live here only; every
// value the paper leaves open is named here with the equation it belongs to.
#include <cstdint>

#include "core/fields.hpp"
#include "track/tcb.hpp"

namespace followd::track {

/// Correlation kernel (paper eq. 20).
enum class KernelType { gaussian, polynomial, linear };

struct TrackerParams {
  // --- KCF (method.md 1.1, paper eq. 8-21) ---
  double padding = 2.5;      ///< sample window side / target side (1.1)
  std::int64_t cell_px = 4;  ///< fHOG cell side (1.1)
  std::int64_t max_template_cells =
      1600;  ///< cap on the feature grid area; bigger windows are resampled down
  std::int64_t min_template_cells =
      300;                        ///< floor on the feature grid area; smaller windows are resampled up
  bool use_colour = true;         ///< add Lab colour channels to the 31 fHOG channels (1.1)
  double colour_weight = 0.5;     ///< scale of the colour channels relative to fHOG
  bool use_histogram = true;      ///< add the colour-histogram likelihood channel P(target | colour) (1.1)
  double histogram_weight = 3.0;  ///< scale of the histogram channel relative to fHOG
  double histogram_learning_rate = 0.04;     ///< colour model interpolation factor at full confidence
  KernelType kernel = KernelType::gaussian;  ///< config words "gaussian", "polynomial", "linear"
  double kernel_sigma = 0.5;                 ///< Gaussian kernel width sigma_k (1.1)
  double poly_a = 1.0;                       ///< polynomial kernel (x.z/N + a)^b
  double poly_b = 2.0;
  double output_sigma_factor = 0.1;  ///< label sigma = sqrt(w h) * factor / cell (1.1)
  double lambda = 1e-4;              ///< ridge regulariser (1.1)
  double learning_rate = 0.02;       ///< model interpolation factor (1.1)
  // --- confidence (1.1, 2.1) ---
  double psr_update_min = 4.0;           ///< below this PSR the model is not updated (occlusion guard)
  double psr_full_update = 6.0;          ///< at or above this PSR the full learning rate applies
  double psr_lost = 4.0;                 ///< PSR below this: lost
  double peak_lost = 0.1;                ///< response peak below this: lost
  double peak_ratio_lost = 0.5;          ///< peak below this fraction of its running mean: lost
  double peak_ratio_update_min = 0.5;    ///< no model update below this peak ratio
  double peak_ratio_full_update = 0.75;  ///< full learning rate from this peak ratio up
  double peak_mean_rate = 0.05;          ///< running mean of confident peaks: interpolation factor
  std::int64_t psr_exclusion_cells = 2;  ///< sidelobe excludes a (2r+1)^2 window around the peak
  // --- wider search on a weak frame (not in the paper: fast camera motion) ---
  double weak_search_shift = 0.5;  ///< a lost-looking frame is also detected in the 8 windows shifted by
                                   ///< this fraction of the window; 0 switches it off
  // --- motion prediction (not in the paper: a target moving fast in the image) ---
  /// The search window is centred at the last centre + gain x the smoothed per-frame motion of the
  /// centre, so a target moving steadily is not sampled where it was (the box trailed a surfer riding
  /// down 0.35 box heights a frame by 7-9 px until the peak fell under the loss judge). The motion is
  /// the image's, the camera's own turn included; gain < 1 damps the overshoot on a stop or a
  /// reversal. 0: off (the window at the last centre). Off by default: at 0.75 (session 17,
  /// track17.md) the OTB AUC 0.700 -> 0.705 and the long-term Surfer f123 loss is gone, but the
  /// long-term eval's recovery 0.692 -> 0.615, false_acq 0.0023 -> 0.048 (Bolt: the box jumps at the
  /// start, lost at f8, another runner re-detected) and prec20 0.732 -> 0.671.
  double motion_gain = 0.0;
  /// Interpolation factor of the smoothed motion, times the frame's trust; a frame that looks lost, a
  /// jump to a shifted window, init, resume and rescale set the motion to 0.
  double motion_rate = 0.5;
  /// The prediction's offset is capped on each axis at this fraction of the window side.
  double motion_cap = 0.1;
  /// The search window moves with the scene shift the camera's own motion caused since the last
  /// frame (Tracker::camera_moved: the guider's heading change, followd-eval --long-term's pan), and the
  /// learnt motion (motion_gain) is then the target's in the scene, the shift taken out. Without it a
  /// pan's or turn's start moves the target out of a window that expects it where it was.
  bool ego_shift = false;
  // --- screening mask (1.2, 1.3) ---
  bool use_tcb_mask = true;  ///< multiply the window by the TCB screening mask m_p (1.3)
  double mask_floor = 0.5;   ///< mask weight outside the band (1.3 step 6); 0.25 measured worse
  bool tcb_extract = false;  ///< extract the TCB from D_F; false: the person-shaped prior only (extraction
                             ///< measured worse, see README)
  TcbParams tcb;             ///< [tracker.tcb]: stability map and TCB (1.2, 1.3)
  // --- scale (1.4, paper eq. 22): a separate 1-D scale filter ---
  bool use_scale = true;             ///< estimate scale with the scale filter (1.4)
  std::int64_t num_scales = 11;      ///< scales S evaluated per frame, odd, >= 3 (eq. 22)
  double scale_step = 1.04;          ///< ratio between neighbouring scales
  double scale_guard = 0.2;          ///< fitted scale more than this fraction off: use the best sample (1.4)
  double scale_learning = 1.0;       ///< smoothing of the scale estimate (1 = take the fit)
  double scale_sigma_factor = 0.25;  ///< scale label sigma = sqrt(S) * factor, in scale steps
  double scale_lambda = 0.01;        ///< scale filter regulariser
  /// Scale filter interpolation factor at full confidence, once the filter holds 1 / rate frames
  /// (before, a running mean of its frames). 0.025 let the box grow to 1.12x in 25 s behind a
  /// walking person (background flowing past the target read as growth; 0.01: 1.06x).
  double scale_learning_rate = 0.01;
  /// Scale samples are resampled to at most this area (px^2). It sets how far one scale step moves
  /// the target's outline in the sample: a person (aspect ~0.3) at 4096 is ~34x120 px, so a 4 % step
  /// moves its top and bottom by ~2.4 px; at 256 (8x32 px) by 0.6 px, too little for the filter to
  /// see on plain clothes (measured: the box stayed at its size while the person walked nearer).
  double scale_model_area = 4096.0;
  /// Share of a scale sample's factor f that stretches its width: the width is scaled by f^share, the
  /// height by f. 1: the box scaled as a whole (DSST); 0: the height's scale alone (a person turning
  /// changes her width, not her height). Measured at 0 (session 16, track16.md): square seeds 1-3
  /// 92.2 / 93.3 / 90.0 -> 94.5 / 95.7 / 96.8 % in band, corner +5-10, but quick 97.3 / 97.4 -> 96.3 /
  /// 95.6 and the OTB AUC 0.700 -> 0.689 (Surfer 0.687 -> 0.620): not the default.
  double scale_width_share = 1.0;
  double min_target_px = 6.0;  ///< boxes thinner than this are widened for sampling
};

void describe(core::FieldVisitor& f, TrackerParams& p);

}  // namespace followd::track
