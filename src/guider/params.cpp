// SPDX-License-Identifier: Apache-2.0
#include "guider/params.hpp"

namespace followd::guider {

void describe(core::FieldVisitor& f, GuiderParams& p) {
  f.integer("acquire_confirm_frames", p.acquire_confirm_frames, {1, 100}, "frames",
            "frames a detected person must persist before following starts");
  f.real("acquire_cone_deg", p.acquire_cone_deg, {1.0, 90.0}, "deg",
         "acquisition: half-angle around the optical axis a candidate's centre must lie in");
  f.real("acquire_match_iou", p.acquire_match_iou, {0.05, 1.0}, "1",
         "acquisition: IoU between consecutive candidates that counts as the same person");
  f.real("acquire_timeout_s", p.acquire_timeout_s, {0.5, 300.0}, "s",
         "acquisition longer than this stops and reports no person found");
  f.real("lost_hold_s", p.lost_hold_s, {0.0, 10.0}, "s",
         "time in LOST (braked, re-detecting near the last position) before the search turn");
  f.real("search_timeout_s", p.search_timeout_s, {0.5, 120.0}, "s",
         "time in LOST/SEARCH before the robot stops and reports the target lost (method.md 2.2)");
  f.real("search_confirm_grace_s", p.search_confirm_grace_s, {0.0, 10.0}, "s",
         "a re-detection candidate that passed every rule and is being confirmed when the search times "
         "out may finish its confirmation (adopted or dropped) up to this much later (0: off; the long walk "
         "at 1 s re-finds her at lap 3's pillar, then adopts the twin at its kiosk: README, session 23)");
  f.real("side_velocity_px", p.side_velocity_px, {0.0, 100.0}, "px/frame",
         "horizontal box speed above which its sign, not its position, gives the search side (2.1)");
  f.real("side_edge_px", p.side_edge_px, {0.0, 100.0}, "px",
         "a box at most this far from a side edge of the image (or over it) when the target is lost "
         "gives that side for the search, before the re-detector's side and the box's motion (a box "
         "stalled at the edge says by its motion nothing about where the person went)");
  f.real("candidate_hold_s", p.candidate_hold_s, {0.0, 10.0}, "s",
         "while lost, a candidate the re-detector is confirming (or a person the people detector found "
         "in the gate in the target's colours) is faced by the search turn instead of swept out of view; "
         "it is kept this long after it was last seen, moved with the robot's rotation since (the "
         "detector sees it on some passes only); 0: only on the frames it is seen. Nothing drives toward "
         "it, and the search time-out still stops the robot");
  f.boolean("search_face_aim", p.search_face_aim,
            "while lost with no candidate, the search turn faces the place the re-detector predicts the "
            "target at (after a no_person loss: where the person's walk at the last presence hits leads, "
            "the walk's gate), clamped to the image edge on that side, instead of sweeping at "
            "servo.search_rate_rad_s toward the search side (the long walk, 171 s: the sweep carried the "
            "person out of the image as they came out from behind a pillar)");
  f.integer("bus_error_limit", p.bus_error_limit, {1, 1000}, "cycles",
            "consecutive failed drive commands or feedback reads before a latched E-STOP");
  f.real("protective_resume_s", p.protective_resume_s, {0.0, 600.0}, "s",
         "a protective stop (an obstacle inside the stop distance: the robot brakes at the emergency "
         "rate) is released once the obstacle has been clear for this long, and the follow goes on with "
         "the same target (a passer-by crossing close); 0: it latches like an E-STOP until clear-estop. "
         "Drive faults, bus errors and the operator's E-STOP always latch");
  f.real("protective_resume_clear_s", p.protective_resume_clear_s, {0.0, 600.0}, "s",
         "a resumable protective stop is released sooner, once the path ahead has been clear for this long "
         "as far as a stop from servo.max_linear_m_s needs (every sensor read, no echo in it): the obstacle "
         "moved off (a passer-by walking on), it did not just fall outside the shorter stop distance of the "
         "braked robot, which waits protective_resume_s; at once when every echo that blocked the path was "
         "measured farther since the stop (servo.moved_off_m: walked off, not a missed ping)");
  f.check(p.lost_hold_s < p.search_timeout_s, "lost_hold_s", "must be shorter than search_timeout_s");
}

}  // namespace followd::guider
