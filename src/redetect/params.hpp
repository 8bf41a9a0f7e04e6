// SPDX-License-Identifier: Apache-2.0
#pragma once
// Re-detection parameters (method.md section 2, paper section IV). Defaults
// live here only; `describe` documents every key for the config file.
#include <cstdint>

#include "core/fields.hpp"

namespace followd::redetect {

/// When the tracker's output stops being the target (method.md 2.1).
struct LossParams {
  double min_peak = 0.10;          ///< response peak below this is a weak frame
  double min_psr = 5.0;            ///< PSR below this is a weak frame
  bool count_tracker_flag = true;  ///< also count the tracker's own per-frame "lost" as weak
  std::int64_t weak_frames = 3;    ///< consecutive weak frames that declare the loss
  double confident_peak = 0.30;    ///< peak at or above this (and PSR) is a confident frame
  double confident_psr = 7.0;      ///< PSR at or above this (and peak) is a confident frame
  double min_inside = 0.5;         ///< box area fraction inside the image below this: lost
  double max_scale_jump = 0.3;     ///< |h/h_prev - 1| above this in one frame: lost
  double max_jump_heights = 1.0;   ///< centre moving more than this many box heights in one frame: lost
  /// With the robot's heading known (odometry): the centre jumping sideways
  /// more than this many box heights in one frame, in the image and beyond
  /// the shift the robot's own rotation gave the scene: lost (0: off).
  double max_scene_jump_heights = 0.5;
  double relative_weak = 0.6;       ///< also weak: peak and PSR both below this x their running levels
  double relative_recover = 0.8;    ///< a weak run ends only on a frame reaching this x both levels
  double level_rate = 0.05;         ///< running-level update rate per accepted frame
  std::int64_t warmup_frames = 10;  ///< frames after a (re)start before the levels are learnt
  // Presence check (redetect/presence_check.hpp): the people detector on the
  // tracked box, against a lock on background that the response cannot tell.
  double presence_period_s = 0.25;  ///< seconds between two checks (0: off)
  std::int64_t presence_misses =
      24;  ///< fewest checks in a row without a person that declare the loss (once armed)
  std::int64_t presence_max_misses = 120;  ///< most misses in a row ever needed (a rarely found target)
  double presence_false_loss = 0.001;      ///< chance of such a miss run for a target found at its hit rate
  double presence_budget_ms = 20.0;  ///< longest one check's detector call may take (the region shrinks)
  // Stall (presence_check.hpp): the box still in the scene, the robot too,
  // no hit since: the box is on something still, the run is shortened.
  double stall_s = 1.0;              ///< the box and the robot still this long make a stall (0: off)
  std::int64_t stall_misses = 8;     ///< the fewest misses in a row that declare a stalled box's loss
  double stall_shift_heights = 0.1;  ///< still: centre within this many box heights, height this fraction
  double stall_travel_m = 0.05;      ///< still: the robot drove less than this
  // Scale re-anchor: the tracker's scale filter barely moves on plain-coloured
  // people (measured), so its box stops following a receding person.
  std::int64_t anchor_hits = 3;  ///< hits in a row agreeing on another height that resize the box (0: off)
  double anchor_margin = 0.2;    ///< |detected / box height - 1| beyond this is another height
  double anchor_agree = 0.1;     ///< the run's ratios within this fraction of their mean agree
  /// A re-anchor grows the box by at most this factor (the rest waits for the next run): a box too
  /// large holds the person's background, which then answers the scale filter (and the KCF model)
  /// and keeps the box large; a box too small still holds the person, which grows it.
  double anchor_max_growth = 1.1;
  /// After a growth cut to anchor_max_growth, hits finding the person taller than the box by more than
  /// this continue it (HOG's 1.13-1.18x readings on square's 0.85x box are inside anchor_margin); the
  /// first hit within it ends that.
  double anchor_continue_margin = 0.1;
  /// Hits finding the person shorter than the box by more than this are another height (instead of
  /// anchor_margin): HOG reads a person 1.0-1.25x too tall, so a 0.85x reading is a box >= 1.18x the
  /// figure, whose background then holds the scale filter (corner seed 5: readings 0.85-0.95 for
  /// 4 s while the box stayed 1.1-1.5x the figure of a person walking off).
  double anchor_shrink_margin = 0.1;
  /// HOG's person box over the person's true height, the excess above the head (the detector takes
  /// 0.8 of its window for the person, the INRIA window holds one as 0.75 of it): a hit finding the
  /// person shorter than the box is read as the detection's height over this, standing on the
  /// detection's bottom. Measured: PETS S2L1 (followd-detect-eval --mode region) median 1.04, the
  /// simulator's figures alone (followd-sim-detect) 1.05, but square's figure 0.99 (its feet read
  /// 0.065 heights high) and a person cut off by the image bottom 0.98. 1: off. Session 15: on shorter
  /// hits only (anchor_bias_taller off) quick seeds 1-3 97.3 / 90.8 / 95.7 -> 97.3 / 97.4 / 97.3 %,
  /// square and the rest as before; on every hit (session 14) square seed 1 fell 92.2 -> 76.8.
  double anchor_detection_bias = 1.05;
  /// anchor_detection_bias corrects also the hits that find the person taller than the box (off: only
  /// shorter ones; a taller hit is taken at its face value, as a box too small still holds the person
  /// and square seed 1's 0.82-0.88x box reaches the growth margin only on the raw reading).
  bool anchor_bias_taller = false;
  bool presence_pad = true;       ///< a region reaching beyond the image is padded (edge replicated)
  double presence_margin = 0.6;   ///< the region is the box grown by this many box heights
  double presence_overlap = 0.5;  ///< a detection is on the box when they share this of the smaller
  /// Slid off (presence_check.hpp): a check right after a hit that finds the person of that hit where
  /// it found her (her box then, moved by the heading's change when known, shared by presence_overlap)
  /// and not on the box, the box moved away from her by more than this many box widths since: the box
  /// was left on the background as she walked on, absent at once (0: off).
  double slid_off_widths = 0.5;
};

/// Ring of snapshots from confident frames (method.md 2.1 "memory").
struct MemoryParams {
  std::int64_t snapshot_every = 5;  ///< confident frames between two snapshots
  std::int64_t freeze_lag = 2;      ///< snapshots skipped back from the newest when freezing
};

/// HOG people detector (Dalal-Triggs, OpenCV's default 64x128 SVM).
struct DetectorParams {
  double hit_threshold = 0.0;      ///< SVM margin a window must exceed
  double scale_step = 1.1;         ///< pyramid scale factor between levels (1.05-1.2)
  std::int64_t max_levels = 12;    ///< pyramid levels at most (bounds the time)
  std::int64_t stride_px = 8;      ///< window stride in (scaled) pixels
  double upscale = 1.5;            ///< magnification of a region of unknown person size
  double window_person_px = 96.0;  ///< person height the 128 px window holds (INRIA margin)
  double budget_ms = 30.0;         ///< longest one detection pass may hold the vision worker
  std::int64_t every_passes = 2;   ///< the detector runs on one search pass in this many
};

/// Verification rules 1-3 and re-location (method.md 2.2-2.3, paper eq. 23-27).
struct RuleParams {
  double accept_threshold = 0.30;  ///< rule 3 epsilon_j: minimum memory response (eq. 25)
  double accept_relative =
      0.85;                  ///< rule 3 also: response >= this x the target's level under a memory (below)
  bool aged_levels = false;  ///< that level: the aged memory's (ring span old) when lower than the tracker's
  bool early_levels = true;  ///< a loss before the levels are learnt: the first frames' levels stand in
  bool check_reference = true;        ///< rule 3 also under the reference snapshot (first confident one)
  double colour_relative = 0.7;       ///< rule 3 also: colour similarity >= this x the target's own level
  double colour_tier_relative = 0.5;  ///< rule 3 colour tier: response >= this x the levels (0: no tier) ...
  double colour_tier_colour =
      0.85;  ///< ... when the colour is >= this x its level and nearer the target than the context
  std::int64_t impostor_probes =
      1;  ///< places probed per tracked frame away from the target: rule 2 in view, impostor tier (0: off)
  bool impostor_people =
      true;  ///< ... and every person the presence check finds beside the target (rule 2 in view)
  bool rule2_by_clothes =
      true;  ///< rule 2 on the colour tier holds only against rivals not told apart by their clothes
  double impostor_window_s =
      10.0;  ///< rule 2 in view holds what the memory answered in view this recently (0: ever)
  double unique_ratio = 1.2;            ///< rule 2 margin: best >= this x the best response elsewhere
  double unique_window_s = 0.3;         ///< rule 2 compares with every response of the passes this recent
  double unique_speed_heights_s = 1.0;  ///< how far a person may have walked since, heights per second
  bool unique_own_trail =
      true;  ///< the best's own places in the passes before (followed pass to pass) are not elsewhere
  double probe_step_widths = 0.75;     ///< spacing of the verifier's probe row across the gate, target widths
  double gate_heights = 1.0;           ///< rule 1: gate radius at loss, in target heights (eq. 23)
  double gate_growth_heights_s = 1.0;  ///< rule 1: gate growth per second lost, in target heights
  double gate_ego_gain = 0.5;          ///< rule 1: extra radius per pixel of ego-motion since loss
  double gate_motion_gain =
      1.0;  ///< rule 1: vertical gate growth per frame lost, x the target's vertical speed
  double gate_motion_floor = 0.05;  ///< ... above this (target heights per frame: the box's bob and jitter)
  double track_gate_heights =
      0.25;  ///< after a no_person loss the colour tier holds only this near the person's walk (below)
  double track_gate_growth_heights_s = 0.1;  ///< ... plus this per second since the last presence hit
  double track_gate_speed_share = 0.5;       ///< ... plus this fraction of the distance the walk predicts
  double track_velocity_window_s = 1.0;      ///< the walk's velocity: over the presence hits this recent
  /// With a depth model with bearings, whatever the loss: the colour and impostor tiers refuse a
  /// candidate standing on the ground this far (plus walk_back_share) behind her place at the last hit,
  /// against her walk over the last hits (0: off) ...
  double walk_back_m = 1.0;
  double walk_back_share = 0.25;    ///< ... plus this fraction of the candidate's distance ...
  double walk_min_speed_m_s = 0.2;  ///< ... when that walk is at least this fast
  /// With the same model, the colour and impostor tiers' confirmation spans this long while her walk
  /// is known (0: off), and the candidate's motion across the line of sight over it must be hers:
  double walk_confirm_s = 0.5;
  double walk_against_m_s = 0.2;  ///< ... not against her walk faster than this ...
  double walk_turn_m_s2 = 1.0;    ///< ... nor changed from it by more than this x the time since her last hit
  double walk_noise_m_s = 0.3;    ///< ... plus this
  double max_size_ratio = 1.6;    ///< a candidate's height within [1/r, r] of the memory's
  double search_walk_speed_m_s = 1.5;  ///< after a loss that range widens as a person walking this fast ...
  double search_max_size_ratio =
      3.0;  ///< ... since last seen changes size, up to this (Redetector::search_size_ratio)
  double rescale_probe_ratio =
      1.2;  ///< a detection beyond [1/r, r] of the memory's height: probed at its own too
  std::int64_t confirm_passes = 2;       ///< consecutive passes that must agree before acceptance
  double confirm_px = 0.5;               ///< agreement radius of two passes, in target heights
  std::int64_t relocate_iterations = 2;  ///< eq. 26-27 probes of a candidate's centre, the first included
  bool relearn_weak_resume =
      true;  ///< a resume on weak evidence (colour tier, rule 2 by the clothes) retrains the filter there
};

struct RedetectParams {
  LossParams loss;
  MemoryParams memory;
  DetectorParams detector;
  RuleParams rules;
};

void describe(core::FieldVisitor& f, RedetectParams& p);

}  // namespace followd::redetect
