// SPDX-License-Identifier: Apache-2.0
#include "track/params.hpp"

#include <string>

namespace followd::track {

void describe(core::FieldVisitor& f, TrackerParams& p) {
  f.real("padding", p.padding, {1.0, 5.0}, "1", "sample window side over target side (1.1)");
  f.integer("cell_px", p.cell_px, {1, 8}, "px", "fHOG cell side (1.1)");
  f.integer("max_template_cells", p.max_template_cells, {64, 16384}, "cells",
            "cap on the feature grid area; larger windows are resampled down (speed)");
  f.integer("min_template_cells", p.min_template_cells, {16, 16384}, "cells",
            "floor on the feature grid area; smaller windows are resampled up");
  f.check(p.min_template_cells <= p.max_template_cells, "min_template_cells",
          "must not exceed max_template_cells");
  f.boolean("use_colour", p.use_colour, "add Lab colour channels to fHOG (1.1)");
  f.real("colour_weight", p.colour_weight, {0.0, 10.0}, "1", "weight of the colour channels");
  f.boolean("use_histogram", p.use_histogram,
            "add the foreground/background colour-histogram likelihood channel (1.1)");
  f.real("histogram_weight", p.histogram_weight, {0.0, 10.0}, "1", "weight of the histogram channel");
  f.real("histogram_learning_rate", p.histogram_learning_rate, {0.0, 1.0}, "1",
         "colour model interpolation factor at full confidence");
  // Stored as an enum (no std::string in the Params), spelled as a word.
  std::string kernel = p.kernel == KernelType::polynomial ? "polynomial"
                       : p.kernel == KernelType::linear   ? "linear"
                                                          : "gaussian";
  f.choice("kernel", kernel, {"gaussian", "polynomial", "linear"}, "correlation kernel (paper eq. 20)");
  p.kernel = kernel == "polynomial" ? KernelType::polynomial
             : kernel == "linear"   ? KernelType::linear
                                    : KernelType::gaussian;
  f.real("kernel_sigma", p.kernel_sigma, {0.01, 10.0}, "1", "Gaussian kernel width (1.1)");
  f.real("poly_a", p.poly_a, {0.0, 10.0}, "1", "polynomial kernel offset (eq. 20)");
  f.real("poly_b", p.poly_b, {1.0, 10.0}, "1", "polynomial kernel degree (eq. 20)");
  f.real("output_sigma_factor", p.output_sigma_factor, {0.01, 1.0}, "1",
         "Gaussian label width over target size (1.1)");
  f.real("lambda", p.lambda, {1e-8, 1.0}, "1", "ridge regulariser (1.1)");
  f.real("learning_rate", p.learning_rate, {0.0, 1.0}, "1", "model interpolation factor (1.1)");
  f.real("psr_update_min", p.psr_update_min, {0.0, 100.0}, "1",
         "no model update below this PSR (occlusion guard)");
  f.real("psr_full_update", p.psr_full_update, {0.0, 100.0}, "1", "full learning rate from this PSR up");
  f.check(p.psr_update_min <= p.psr_full_update, "psr_update_min", "must not exceed psr_full_update");
  f.real("psr_lost", p.psr_lost, {0.0, 100.0}, "1", "PSR below this: target lost (2.1)");
  f.real("peak_lost", p.peak_lost, {0.0, 1.0}, "1", "response peak below this: target lost (2.1)");
  f.real("peak_ratio_lost", p.peak_ratio_lost, {0.0, 1.0}, "1",
         "peak below this fraction of its running mean: target lost (2.1)");
  f.real("peak_ratio_update_min", p.peak_ratio_update_min, {0.0, 1.0}, "1",
         "no model update below this peak ratio (occlusion guard)");
  f.real("peak_ratio_full_update", p.peak_ratio_full_update, {0.0, 1.0}, "1",
         "full learning rate from this peak ratio up");
  f.check(p.peak_ratio_update_min <= p.peak_ratio_full_update, "peak_ratio_update_min",
          "must not exceed peak_ratio_full_update");
  f.real("peak_mean_rate", p.peak_mean_rate, {0.0, 1.0}, "1",
         "interpolation factor of the running mean of confident peaks");
  f.integer("psr_exclusion_cells", p.psr_exclusion_cells, {0, 10}, "cells",
            "half-side of the window around the peak left out of the sidelobe");
  f.real("weak_search_shift", p.weak_search_shift, {0.0, 1.0}, "1",
         "on a frame that looks lost, also detect in the 8 windows shifted by this fraction of the "
         "window and move to the strongest one confident enough for a full-rate update (a camera jerk "
         "moves the target out of the window); "
         "0: off");
  f.real("motion_gain", p.motion_gain, {0.0, 1.5}, "1",
         "the search window is centred at the last centre + this x the smoothed per-frame motion of the "
         "centre (a target moving fast in the image, the camera's turn included; < 1 damps a stop or a "
         "reversal); 0: off");
  f.real("motion_rate", p.motion_rate, {0.0, 1.0}, "1",
         "interpolation factor of the smoothed motion, times the frame's trust (a lost-looking frame, a "
         "shifted-window jump, init, resume and rescale reset it to 0)");
  f.real("motion_cap", p.motion_cap, {0.0, 0.5}, "1",
         "the predicted offset is capped on each axis at this fraction of the window side");
  f.boolean("ego_shift", p.ego_shift,
            "the search window moves with the scene shift the camera's own motion caused since the last "
            "frame (the robot's heading change; followd-eval's pan), and the learnt motion (motion_gain) "
            "is the target's in the scene");
  f.boolean("use_tcb_mask", p.use_tcb_mask, "weight samples by the TCB screening mask (1.3)");
  f.real("mask_floor", p.mask_floor, {0.0, 1.0}, "1", "mask weight outside the band (1.3 step 6)");
  f.boolean("tcb_extract", p.tcb_extract,
            "extract the TCB from the stability map; false: person-shaped prior mask only (1.3)");
  f.table("tcb", "feature stability map and target contour band (method.md 1.2, 1.3)",
          [&](core::FieldVisitor& t) { describe(t, p.tcb); });
  f.boolean("use_scale", p.use_scale, "estimate scale with the separate scale filter (1.4)");
  f.integer("num_scales", p.num_scales, {3, 65}, "1", "scales of the scale filter per frame (eq. 22)");
  f.check(p.num_scales % 2 == 1, "num_scales", "must be odd");
  f.real("scale_step", p.scale_step, {1.001, 1.5}, "1", "ratio between neighbouring scales");
  f.real("scale_guard", p.scale_guard, {0.0, 1.0}, "1",
         "fitted scale change beyond this fraction falls back to the best sample (1.4)");
  f.real("scale_learning", p.scale_learning, {0.0, 1.0}, "1", "smoothing of the scale estimate");
  f.real("scale_sigma_factor", p.scale_sigma_factor, {0.01, 10.0}, "1",
         "scale label sigma = sqrt(num_scales) * factor, in scale steps (1.4)");
  f.real("scale_lambda", p.scale_lambda, {1e-8, 10.0}, "1", "scale filter regulariser (1.4)");
  f.real("scale_learning_rate", p.scale_learning_rate, {0.0, 1.0}, "1",
         "scale filter interpolation factor at full confidence, once the filter holds 1 / rate frames "
         "(a running mean of its frames before) (1.4)");
  f.real("scale_model_area", p.scale_model_area, {64.0, 16384.0}, "px^2",
         "scale samples are resampled to at most this area; it sets how many px one scale step moves "
         "the target's outline (a person at 4096: ~2.4 px per 4 % step, at 256: 0.6 px, which the "
         "filter cannot see on plain clothes) (1.4)");
  f.real("scale_width_share", p.scale_width_share, {0.0, 1.0}, "1",
         "a scale sample's factor f stretches its width by f^share and its height by f: 1 scales the box "
         "as a whole, 0 reads the height's scale alone (a person turning changes her width) (1.4)");
  f.real("min_target_px", p.min_target_px, {1.0, 100.0}, "px",
         "thinner boxes are widened to this for sampling");
}

}  // namespace followd::track
