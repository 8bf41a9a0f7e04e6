// SPDX-License-Identifier: Apache-2.0
#include "redetect/params.hpp"

namespace followd::redetect {

void describe(core::FieldVisitor& f, RedetectParams& p) {
  f.table("loss", "when the tracked box stops being the target (method.md 2.1)", [&](core::FieldVisitor& s) {
    auto& l = p.loss;
    s.real("min_peak", l.min_peak, {0.0, 1.0}, "1", "a frame with a lower response peak is weak");
    s.real("min_psr", l.min_psr, {0.0, 100.0}, "1", "a frame with a lower PSR is weak");
    s.boolean("count_tracker_flag", l.count_tracker_flag,
              "count the tracker's own per-frame lost flag as a weak frame (it catches a drift "
              "onto the background; it also fires on fast camera pans)");
    s.integer("weak_frames", l.weak_frames, {1, 100}, "frames",
              "consecutive weak frames that declare the target lost");
    s.real("confident_peak", l.confident_peak, {0.0, 1.0}, "1",
           "peak at or above which a frame may enter the memory");
    s.real("confident_psr", l.confident_psr, {0.0, 100.0}, "1",
           "PSR at or above which a frame may enter the memory");
    s.real("min_inside", l.min_inside, {0.0, 1.0}, "1",
           "box area fraction inside the image below which the target has left");
    s.real("max_scale_jump", l.max_scale_jump, {0.0, 10.0}, "1",
           "relative box-height change in one frame that declares a loss");
    s.real("max_jump_heights", l.max_jump_heights, {0.0, 10.0}, "heights",
           "centre jump in one frame, in box heights, that declares a loss");
    s.real("max_scene_jump_heights", l.max_scene_jump_heights, {0.0, 10.0}, "heights",
           "with the robot's odometry: a sideways centre jump in one frame, in box heights, both in the "
           "image and beyond the image shift of the robot's own rotation, that declares a loss (the "
           "tracker jumped onto something else while the camera turned) (0: off)");
    s.real("relative_weak", l.relative_weak, {0.0, 1.0}, "1",
           "a frame is also weak when its peak and its PSR both fall below this fraction of their running "
           "levels learnt on this target (0: absolute thresholds only)");
    s.real("relative_recover", l.relative_recover, {0.0, 2.0}, "1",
           "a run of weak frames ends only on a frame whose peak and PSR reach this fraction of the "
           "levels; frames in between neither end nor extend it");
    s.real("level_rate", l.level_rate, {0.001, 1.0}, "1",
           "update rate of the running peak and PSR levels (frames that are not weak)");
    s.integer("warmup_frames", l.warmup_frames, {0, 1000}, "frames",
              "frames after a start before the levels are learnt (a fresh model overshoots)");
    s.real("presence_period_s", l.presence_period_s, {0.0, 60.0}, "s",
           "seconds between two presence checks: the people detector on a region around the tracked box "
           "(a lock on static background keeps a high peak; 0: off)");
    s.integer("presence_misses", l.presence_misses, {1, 1000}, "checks",
              "fewest presence checks in a row that find no person on the box and declare the target lost "
              "(no_person), once a check has found the person on it since the start (the detector misses "
              "real people now and then, so span seconds)");
    s.integer("presence_max_misses", l.presence_max_misses, {1, 10000}, "checks",
              "most misses in a row a loss ever needs: the run needed grows as the detector's hit rate on "
              "this target falls (presence_false_loss), up to this bound");
    s.real("presence_false_loss", l.presence_false_loss, {1e-9, 0.5}, "1",
           "the miss run that declares the loss is the shortest one a target still in view, found at "
           "the hit rate observed on it (hits / checks up to the last hit, independent checks), would "
           "give with at most this chance: n = ln(p) / ln(1 - rate), within [presence_misses, "
           "presence_max_misses]");
    s.real("presence_budget_ms", l.presence_budget_ms, {0.1, 1000.0}, "ms",
           "longest one presence check's detector call may take: the region's margin shrinks (to 0.2 box "
           "heights) to fit the expected time, and a check that does not fit even then is skipped "
           "(neither hit nor miss)");
    s.real("stall_s", l.stall_s, {0.0, 60.0}, "s",
           "with the robot's odometry: the tracked box still in the scene (centre less the heading's "
           "shift, height) and the robot not driving for this long, with no presence hit since, is a "
           "stall: the box is on something still (an occluder the person walked behind) and the loss "
           "needs only stall_misses misses (0: off)");
    s.integer("stall_misses", l.stall_misses, {1, 1000}, "checks",
              "fewest presence misses in a row that declare a stalled box's target lost (with the hit-rate "
              "run of presence_false_loss, if longer)");
    s.real("stall_shift_heights", l.stall_shift_heights, {0.0, 1.0}, "heights",
           "still: the box's scene centre moved less than this many box heights and its height changed "
           "less than this fraction since the still span began");
    s.real("stall_travel_m", l.stall_travel_m, {0.0, 10.0}, "m",
           "still: the robot drove less than this since the still span began");
    s.check(l.stall_misses <= l.presence_misses, "stall_misses", "must not be above presence_misses");
    s.integer("anchor_hits", l.anchor_hits, {0, 100}, "checks",
              "scale re-anchor: this many presence hits in a row that give the person another height than "
              "the box's (anchor_margin), agreeing with each other (anchor_agree), resize the tracked box "
              "to that height around its centre (the tracker's scale filter barely moves on plain-coloured "
              "people, so its box stops following a receding one; 0: off)");
    s.real("anchor_margin", l.anchor_margin, {0.0, 1.0}, "1",
           "a hit gives another height when |detected height / box height - 1| exceeds this");
    s.real("anchor_agree", l.anchor_agree, {0.0, 1.0}, "1",
           "the hits of a run agree when each ratio is within this fraction of the run's mean");
    s.real("anchor_max_growth", l.anchor_max_growth, {1.0, 10.0}, "1",
           "a re-anchor grows the box by at most this factor, a larger growth waits for the next run (a "
           "box too large holds the person's background, which answers the scale filter and keeps it "
           "large: corner, a box re-anchored 1.23x on a person HOG measured on the padded region stayed "
           "480 px while the person walked off to 170 px; a box too small still holds the person)");
    s.real("anchor_continue_margin", l.anchor_continue_margin, {0.0, 1.0}, "1",
           "after a growth cut to anchor_max_growth, hits that find the person taller than the box by "
           "more than this (instead of anchor_margin) continue the growth, until a hit finds the person "
           "within it (square: the cut box stayed 0.85-0.9x the person while HOG read 1.13-1.18x it)");
    s.check(l.anchor_continue_margin <= l.anchor_margin, "anchor_continue_margin",
            "must not be above anchor_margin");
    s.real("anchor_shrink_margin", l.anchor_shrink_margin, {0.0, 1.0}, "1",
           "hits that find the person shorter than the box by more than this (instead of anchor_margin) "
           "give another height: HOG reads a person 1.0-1.25x too tall, so a shorter reading is a box "
           "too large, whose background holds the tracker's scale filter (corner: readings 0.85-0.95 "
           "for 4 s while the box stayed 1.1-1.5x the figure of a person walking off)");
    s.check(l.anchor_shrink_margin <= l.anchor_margin, "anchor_shrink_margin",
            "must not be above anchor_margin");
    s.real("anchor_detection_bias", l.anchor_detection_bias, {0.5, 2.0}, "1",
           "the people detector's box over the person's true height (its excess lies above the head): "
           "a hit finding the person shorter than the box is read as the detection's height over this, "
           "standing on its bottom (measured median: PETS S2L1 1.04, the simulator's figures 1.05, "
           "square's 0.99; quick seed 2 90.8 -> 97.4 %: its box 1.1-1.2x the figure, HOG's raw 0.90-0.95x "
           "readings lay inside anchor_shrink_margin; 1: off)");
    s.boolean("anchor_bias_taller", l.anchor_bias_taller,
              "anchor_detection_bias corrects also the hits that find the person taller than the box "
              "(false: only the shorter ones, a taller hit is read at its face value: a box too small "
              "still holds the person, and square seed 1's 0.82-0.88x box reaches anchor_margin only on "
              "the raw reading, 1.13-1.20x)");
    s.check(l.presence_max_misses >= l.presence_misses, "presence_max_misses",
            "must not be below presence_misses");
    s.real("presence_margin", l.presence_margin, {0.0, 3.0}, "heights",
           "the presence check's region is the box grown by this many box heights on each side");
    s.boolean("presence_pad", l.presence_pad,
              "the part of the presence check's region beyond the image is filled by replicating the "
              "image's edge, so that the detector's window (1.25 person heights tall) fits around a person "
              "cut off at the image's edge or taller than the image (a robot close behind the person); "
              "false: the region is clipped to the image and such a person cannot be found");
    s.real("presence_overlap", l.presence_overlap, {0.0, 1.0}, "1",
           "a detection is the person on the box when their intersection is this fraction of the "
           "smaller of the two");
    s.real("slid_off_widths", l.slid_off_widths, {0.0, 10.0}, "widths",
           "a presence check right after a hit that finds the person of that hit where it found her, "
           "not on the box, the box moved away from her by more than this many box widths since: the box "
           "stayed on the background as she walked on, the target is lost at once (0: off)");
    s.check(l.confident_peak >= l.min_peak, "confident_peak", "must not be below min_peak");
  });
  f.table("memory", "target memory: filter snapshots of confident frames (method.md 2.1)",
          [&](core::FieldVisitor& s) {
            auto& m = p.memory;
            s.integer("snapshot_every", m.snapshot_every, {1, 1000}, "frames",
                      "confident frames between two memory snapshots");
            s.integer("freeze_lag", m.freeze_lag, {0, 7}, "snapshots",
                      "snapshots skipped back from the newest when freezing, to drop pre-loss drift");
          });
  f.table("detector", "HOG people detector (method.md 2.2)", [&](core::FieldVisitor& s) {
    auto& d = p.detector;
    s.real("hit_threshold", d.hit_threshold, {-5.0, 5.0}, "1", "SVM margin a window must exceed");
    s.real("scale_step", d.scale_step, {1.01, 2.0}, "1", "pyramid scale factor between levels");
    s.integer("max_levels", d.max_levels, {1, 64}, "levels", "pyramid levels at most");
    s.integer("stride_px", d.stride_px, {4, 32}, "px", "window stride (multiple of 4)");
    s.check(d.stride_px % 4 == 0, "stride_px", "must be a multiple of the 4 px HOG block stride");
    s.real("upscale", d.upscale, {1.0, 4.0}, "1",
           "magnification of a region where the person size is unknown");
    s.real("window_person_px", d.window_person_px, {32.0, 128.0}, "px",
           "person height inside the 128 px detection window");
    s.real("budget_ms", d.budget_ms, {1.0, 1000.0}, "ms",
           "longest one detection pass may hold the vision worker");
    s.integer("every_passes", d.every_passes, {1, 100}, "passes",
              "the people detector runs on one search pass in this many (the others only probe "
              "the memorised filter along the gate)");
  });
  f.table("rules", "candidate verification and re-location (method.md 2.2-2.3)", [&](core::FieldVisitor& s) {
    auto& r = p.rules;
    s.real("accept_threshold", r.accept_threshold, {0.0, 1.0}, "1",
           "rule 3 epsilon_j: minimum memory response of the accepted candidate (eq. 25)");
    s.real("accept_relative", r.accept_relative, {0.0, 2.0}, "1",
           "rule 3 also: minimum response (peak and PSR) as a fraction of the level the true target "
           "reaches under a memory: the tracker's level on confident frames before the loss, or the "
           "aged level (aged_levels) when lower (0: off)");
    s.boolean("aged_levels", r.aged_levels,
              "rule 3 relative to how a memory as old as the ring answers the tracked target (the oldest "
              "snapshot probed at every new one), when that is lower than the tracker's frame-to-frame "
              "level: a target found again after a while answers an old memory, not a fresh one. Off: "
              "measured in followd-eval --long-term it let other pedestrians pass on PETS (false "
              "acquisitions 0.0015 -> 0.034) without recovering more events (0.308 both)");
    s.boolean("early_levels", r.early_levels,
              "rule 3 for a target lost before its levels are learnt (the memory's need two snapshots, "
              "the loss detector's a warm-up): the mean peak and PSR of the confident frames since the "
              "start stand in for the tracker's and the reference's levels (the memory then holds only "
              "the start's snapshot), the colour similarity to the start for the colour level. Off: "
              "nothing is adopted then");
    s.boolean("check_reference", r.check_reference,
              "rule 3 also under the reference snapshot (the first confident one after the start): "
              "its peak relative to its own level on the tracked target, its PSR at the loss floor "
              "min_psr (relative to the level the PSR favoured other people over returning targets: "
              "followd-eval --long-term, recovery 0.615 -> 0.692 with false acquisitions unchanged)");
    s.real("colour_relative", r.colour_relative, {0.0, 1.0}, "1",
           "rule 3 also: the candidate's colour signature (RGB histogram of the middle of the box) "
           "must be this alike to the frozen snapshot's, as a fraction of how alike the tracked "
           "target stayed to itself between snapshots (0: off)");
    s.real("colour_tier_relative", r.colour_tier_relative, {0.0, 2.0}, "1",
           "rule 3 colour tier: a returning target answers an old memory weakly (peak and PSR about "
           "0.5-0.7 of the tracked levels in followd-eval --long-term), so a candidate whose colour "
           "vouches for it (colour_tier_colour) needs only this fraction of the peak levels under the "
           "memory and the reference, its PSR only the loss floor min_psr (the accept_threshold floor "
           "still applies; 0: no tier)");
    s.real("colour_tier_colour", r.colour_tier_colour, {0.0, 1.0}, "1",
           "the colour tier's colour test: similarity to the frozen snapshot >= this x the target's "
           "own level and to the colours at the start x their level, and higher than to every hard "
           "negative (the patches in view most like the target while it was tracked: another player "
           "in the same kit, the background) by more than the target's own variation");
    s.integer("impostor_probes", r.impostor_probes, {0, 100}, "places/frame",
              "on each confident tracked frame the newest memory snapshot and the reference are probed "
              "at this many places along the target's row away from it, and their highest answers kept "
              "(what else in view they answer). Rule 2 in view: every candidate's memory response must "
              "reach unique_ratio x the memory's (the target is unique; Bolt's runners in the next lanes "
              "answered it above Bolt). Impostor tier of rule 3: a candidate the reference answers at "
              "unique_ratio x the reference's, with the colour tier's response (colour_tier_relative, "
              "PSR at min_psr) and the colours at colour_relative x their levels, passes where the "
              "clothes do not tell the target from the surroundings. Measured in followd-eval "
              "--long-term: 0 -> 1: absent_tnr 0.927 -> 0.993, recovery 0.385 -> 0.615, false "
              "acquisitions 0.0587 -> 0.0023 (2 places: the same but prec20 0.710 vs 0.733; the tier "
              "without rule 2 in view: 0.931 / 0.615 / 0.0583). Cost: 2 probes per place, about 0.6 ms "
              "each at OTB sizes. 0: off");
    s.boolean("impostor_people", r.impostor_people,
              "with impostor_probes on, the memory and the reference are also probed at every person the "
              "presence check's detector finds beside the target (not the one on the box; a peak on the "
              "target itself is not counted): the neighbour right beside or behind the target, whom the "
              "row's probes keep two widths off. Measured in followd-eval --long-term: PETS09's walker "
              "beside the target, adopted at f101 (memory 0.44, the row's bar 0.290), is refused (bar "
              "0.376): false acquisitions 0.0031 -> 0.0023 (noego 0.0027 -> 0.0015), recovery unchanged "
              "(0.692), every other sequence identical. Cost: 2 probes per person found, on the checks' "
              "frames only");
    s.boolean("rule2_by_clothes", r.rule2_by_clothes,
              "rule 2 (the target is unique) against rivals whose clothes tell them apart: a candidate "
              "on rule 3's colour tier (its colours the target's) must beat only what the memory answered "
              "in view, and in the recent passes, in the target's clothes (colour at colour_tier_colour x "
              "the level); a rival in other clothes that the memory answers as high or higher (PETS09: a "
              "walker beside the target, memory 0.44 against the returning target's 0.31-0.33, colours "
              "0.67-0.70 against 0.84-0.86) does not block it, and when the best of a pass is such a "
              "rival the strongest candidate more than a width from it is judged too. So is a candidate "
              "on strict rule 3 whose colours pass the tier's colour test (stronger evidence under the "
              "memory is not judged harder); the impostor tier still beats every answer");
    s.real("impostor_window_s", r.impostor_window_s, {0.0, 600.0}, "s",
           "rule 2 in view holds against the memory's highest answer away from the target over this "
           "many seconds of tracking before the loss (a windowed maximum, on the frames' clock; "
           "0: over the whole track). A look-alike that left the view long ago is no longer in the "
           "scene the robot searches, and the snapshot that answered it is long out of the memory's "
           "ring; one seen in the window still blocks every candidate it could be. Without a clock "
           "(on_tracking without now_s) nothing is forgotten");
    s.real("unique_ratio", r.unique_ratio, {1.0, 5.0}, "1",
           "rule 2 margin: the best response must reach this multiple of the best response found "
           "more than a target width away in the recent passes (two look-alikes: adopt neither)");
    s.real("unique_window_s", r.unique_window_s, {0.0, 5.0}, "s",
           "rule 2 compares the best with the responses of every pass this recent (the probe row is "
           "swept over several passes; 0: this pass only)");
    s.real("unique_speed_heights_s", r.unique_speed_heights_s, {0.0, 10.0}, "heights/s",
           "an older response counts as elsewhere only beyond the distance a person walks since, "
           "in target heights per second (it may be the best candidate itself, moved), and, "
           "vertically, beyond the target's own vertical motion before the loss in as many passes "
           "(gate_motion_gain, gate_motion_floor)");
    s.boolean("unique_own_trail", r.unique_own_trail,
              "rule 2 does not count the best's own trail as elsewhere: the best of each pass, "
              "followed pass to pass while it moves at most confirm_px heights from the one before, "
              "is one object, and the responses near it in each of those passes (a width across, half "
              "a height up or down) are its own places. Without it a target that moves in the image "
              "faster than a person walks (the camera turning with no ego-motion input, "
              "followd-eval --long-term followd-noego) is refused for where it was a few passes "
              "before. Responses off the trail still count, another candidate's too (a jump starts a "
              "new trail)");
    s.real("probe_step_widths", r.probe_step_widths, {0.1, 5.0}, "widths",
           "spacing of the memorised filter's probes along the gate (each probe's response covers "
           "the offsets around it, eq. 26-27), in target widths across; rows of a gate grown by the "
           "target's vertical motion (gate_motion_gain) are this many target heights apart");
    s.real("gate_heights", r.gate_heights, {0.0, 20.0}, "heights",
           "rule 1: gate radius around the last centre at loss (eq. 23)");
    s.real("gate_growth_heights_s", r.gate_growth_heights_s, {0.0, 20.0}, "heights/s",
           "rule 1: gate growth per second lost");
    s.real("gate_ego_gain", r.gate_ego_gain, {0.0, 5.0}, "1",
           "rule 1: extra gate radius per pixel of the robot's own rotation");
    s.real("gate_motion_gain", r.gate_motion_gain, {0.0, 5.0}, "1",
           "rule 1: the gate is flat (people walk on the ground), but a target seen moving up or down "
           "in the image before the loss (camera tilt, a slope, a wave) may go on that way: the gate "
           "grows on that side (up or down) by this x its vertical speed then (px per frame) per search "
           "pass, and the probes cover it in rows (0: flat gate, one probe row)");
    s.real("gate_motion_floor", r.gate_motion_floor, {0.0, 1.0}, "heights/frame",
           "the vertical speed that counts for gate_motion_gain is what exceeds this: the bob and jitter "
           "of a walking person's box (at the losses in followd-eval --long-term: walkers 0.002-0.025 "
           "target heights per frame, the surfer riding a wave 0.13-0.28)");
    s.real("track_gate_heights", r.track_gate_heights, {0.0, 20.0}, "heights",
           "after a no_person loss the colour tier of rule 3 holds only for a candidate this near (in "
           "heights of the person at the last presence hit, horizontally) to where the person's own "
           "walk leads: the place at the last hit, moved by the robot's rotation since and by the "
           "person's scene velocity over the last hits (track_velocity_window_s) for the time since "
           "that hit. A twin in the target's clothes elsewhere in the (wide) rule-1 gate does not "
           "pass on its colours; the strict rule 3 is not limited by it");
    s.real("track_gate_growth_heights_s", r.track_gate_growth_heights_s, {0.0, 20.0}, "heights/s",
           "the walk's gate grows by this per second since the last presence hit (0.1 heights/s: a "
           "change of the person's sideways speed of about 0.17 m/s)");
    s.real("track_gate_speed_share", r.track_gate_speed_share, {0.0, 5.0}, "1",
           "and by this fraction of the distance the walk's velocity predicts since the hit (the "
           "person may have slowed down or sped up behind the occluder)");
    s.real("track_velocity_window_s", r.track_velocity_window_s, {0.0, 10.0}, "s",
           "the walk's velocity is the scene displacement (image x less the robot's heading) from "
           "the oldest presence hit this recent before the last hit to the last hit, per second "
           "(no earlier hit: the person counts as standing)");
    s.real("walk_back_m", r.walk_back_m, {0.0, 100.0}, "m",
           "with the camera model (the box's distance from its height, its bearing) and the robot's "
           "odometry, after any loss the colour and impostor tiers of rule 3 refuse a candidate "
           "standing on the ground more than this (plus walk_back_share of its distance) behind the "
           "target's place at the last presence "
           "hit, against her walk over the last hits (track_velocity_window_s); the strict rule 3 is "
           "not limited by it (0: off). The long walk's twin, in her clothes and walking the other "
           "way while she was hidden behind the kiosk, was adopted on the impostor tier 19.5 s after "
           "the loss, the rule-1 gate over the whole view");
    s.real("walk_back_share", r.walk_back_share, {0.0, 10.0}, "1",
           "walk_back_m's margin grows by this fraction of the candidate's distance (a place from a box "
           "height is as wrong as the height: pillar seed 2's target, re-found 0.07 s after a loss "
           "5.5 m away, stood 1.05 m behind her last hit's place)");
    s.real("walk_min_speed_m_s", r.walk_min_speed_m_s, {0.0, 10.0}, "m/s",
           "walk_back_m holds only when that walk is at least this fast (a standing person has no "
           "direction)");
    s.real("walk_confirm_s", r.walk_confirm_s, {0.0, 5.0}, "s",
           "with the camera model and the odometry, while her walk over the last hits is known (at "
           "least walk_min_speed_m_s), a candidate on the colour or impostor tier of rule 3 is "
           "confirmed over this long (not only confirm_passes) and its own motion across the line of "
           "sight over those passes (a least-squares fit of its places on the ground, the robot's "
           "travel and rotation taken out; along the line of sight a box height is too noisy) must be "
           "a walk she can have: refused when it goes against her walk faster than walk_against_m_s, "
           "or differs from her walk's component by more than walk_noise_m_s + walk_turn_m_s2 x the "
           "time since her last hit (0: off, the plain count). The long walk's twin, in her clothes, "
           "crossed the view at 0.8 m/s the other way while she was hidden behind the kiosk and was "
           "adopted 10 s after the loss; the strict rule 3 is not limited by it");
    s.real("walk_against_m_s", r.walk_against_m_s, {0.0, 10.0}, "m/s",
           "walk_confirm_s refuses a candidate moving against her walk (its velocity's component "
           "along her walk's direction) faster than this: a walker does not come back the way she "
           "went; standing still, or turned off to a side, is allowed");
    s.real("walk_turn_m_s2", r.walk_turn_m_s2, {0.0, 100.0}, "m/s^2",
           "walk_confirm_s: how fast her velocity may have changed since her last hit (the time since "
           "it to the end of the confirmation): soon after a loss a candidate crossing the view "
           "unlike her walk is not her");
    s.real("walk_noise_m_s", r.walk_noise_m_s, {0.0, 10.0}, "m/s",
           "walk_confirm_s: the velocity difference always allowed (the fit's noise, her walk's)");
    s.real("max_size_ratio", r.max_size_ratio, {1.0, 10.0}, "1",
           "candidate height within [1/r, r] of the memorised height; the presence check's range "
           "for its hits, and the search's right after a loss");
    s.real("search_walk_speed_m_s", r.search_walk_speed_m_s, {0.0, 10.0}, "m/s",
           "after a loss the search's range (the people detector's scale pyramid and the size filter "
           "on its boxes) widens to (d + v t) / d: a person last seen at distance d (from the box "
           "height, camera.fy_px and servo.person_height_m; after a no_person loss at the last "
           "presence hit) walking away at this speed v for the t seconds since, and the same ratio "
           "nearer (0: stays max_size_ratio). The long walk's person was back 165-246 px tall against "
           "the memory's 412 px, 8 s after walking away behind a pillar");
    s.real("search_max_size_ratio", r.search_max_size_ratio, {1.0, 10.0}, "1",
           "the search's widened range at most this (a wider pyramid costs detector time and "
           "proposes smaller and smaller things)");
    s.real("rescale_probe_ratio", r.rescale_probe_ratio, {1.0, 10.0}, "1",
           "a detected person taller or shorter than the memory's height by more than this factor "
           "is probed twice: on the sample scaled for the memory's height and on the one scaled for "
           "the detection's, so that the person fills the memory's template (a person who walked "
           "nearer or away while out of view; the sim's long walk: back 1.6x smaller); the higher "
           "answer is the candidate, re-located, verified and handed back at that height");
    s.integer("confirm_passes", r.confirm_passes, {1, 10}, "passes",
              "consecutive agreeing passes before a candidate is accepted");
    s.real("confirm_px", r.confirm_px, {0.0, 5.0}, "heights",
           "how close two passes' centres must be to agree");
    s.integer("relocate_iterations", r.relocate_iterations, {1, 5}, "1",
              "eq. 26-27 probes of a candidate's centre, the first one included");
    s.boolean("relearn_weak_resume", r.relearn_weak_resume,
              "a target resumed on weak evidence under the memory (rule 3's colour tier, or rule 2 by "
              "the clothes alone) comes back in a pose the frozen memory answers weakly: the tracker's "
              "filter is retrained on the found box (the colour model keeps its history); a strict resume "
              "keeps the memory's model. Measured in followd-eval --long-term: followd prec20 0.707 -> "
              "0.732 (Couple 0.48 -> 0.94: resumed at f77 and kept, where the memory's model lost it "
              "again and it was resumed at f83; Woman 0.926 -> 0.932), noego 0.657 -> 0.670; recovery, "
              "absent_tnr and false acquisitions unchanged. Retraining at every resume raised prec20 to "
              "0.745 but cost 2 of 13 recoveries (s13, the memory's later snapshots are of the retrained "
              "model)");
  });
}

}  // namespace followd::redetect
