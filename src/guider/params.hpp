// SPDX-License-Identifier: Apache-2.0
#pragma once
// Follow state machine parameters. Defaults live here only.
#include "core/fields.hpp"

namespace followd::guider {

struct GuiderParams {
  // Acquisition (`start` without a box): the detected person nearest the
  // image centre inside a frontal cone, the same person over N frames.
  int acquire_confirm_frames = 5;   ///< frames a detected person must persist before FOLLOW
  double acquire_cone_deg = 20.0;   ///< half-angle around the optical axis a candidate must lie in
  double acquire_match_iou = 0.3;   ///< IoU between consecutive candidates to count as "same person"
  double acquire_timeout_s = 10.0;  ///< ACQUIRE longer than this -> STOPPED
  // Loss (method.md 2.1): LOST (brake, re-detect near the last position),
  // then SEARCH (active turn toward the side it left), then STOPPED.
  double lost_hold_s = 0.5;       ///< LOST before the active search turn starts
  double search_timeout_s = 8.0;  ///< LOST + SEARCH longer than this -> STOPPED, target reported lost
  /// A confirmation under way at the time-out (Reacquirer::confirming) may end first, this much longer at
  /// most (0: off). Off by default: at 1 s the long walk re-finds her at lap 3's pillar (its confirmation
  /// had 15 of 16 passes at the time-out) but then reaches lap 3's kiosk, where the strict rule adopts the
  /// twin in her clothes while she is hidden (294 distractor frames; README, session 23).
  double search_confirm_grace_s = 0.0;
  double side_velocity_px = 2.0;  ///< |horizontal box velocity| (px/frame) above which it decides the side
  double side_edge_px = 4.0;      ///< a box this close to (or over) a side edge at the loss: that side
  /// Lost: a re-detection candidate (Reacquirer::pending_candidate) is kept
  /// for the servo this long after the re-acquirer last reported it, moved
  /// with the robot's rotation since (the detector sees it on some passes only).
  double candidate_hold_s = 0.5;
  /// Lost with no candidate: the search turn faces the place the
  /// re-acquirer predicts the target at (Reacquirer::search_aim), when it
  /// has one, instead of sweeping toward the search side.
  bool search_face_aim = true;
  // Servo stage safety that belongs to the pipeline, not the control law.
  int bus_error_limit = 3;  ///< consecutive drive errors before a latched E-STOP
  /// The law's protective stop (an obstacle inside the stop distance) is
  /// released after the obstacle has been clear this long, and the follow
  /// goes on; 0: it latches as an E-STOP until clear-estop.
  double protective_resume_s = 2.0;
  /// Sooner, this long after the path ahead is clear for a stop from full
  /// speed (no echo in it): the obstacle has moved off (a passer-by), it did
  /// not just fall outside the shorter stop distance of the braked robot.
  double protective_resume_clear_s = 0.5;
};

void describe(core::FieldVisitor& f, GuiderParams& p);

}  // namespace followd::guider
