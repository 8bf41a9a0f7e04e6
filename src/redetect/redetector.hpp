// SPDX-License-Identifier: Apache-2.0
#pragma once
// The re-detector the guider calls once per frame (method.md 2, paper IV).
//
//   Redetector rd(params, detector, appearance);
//   rd.start(frame, box);                       // a new target, tracker initialised on it
//   loop:
//     if (!rd.lost()) {
//       auto r = tracker.update(frame);
//       auto v = rd.on_tracking(frame, r);      // loss decision + memory
//       if (v.lost) -> Measurement{kLost, search_side()}, servo turns that way
//     } else {
//       auto box = rd.search(frame, seconds_lost, ego_px, travel_m);
//       if (box) -> tracker was resumed on *box with the memorised model
//       else if (seconds_lost > guider.search_timeout_s) -> stop, target gone
//     }
//
// search() runs one time-bounded pass per call. The rule-1 gate (a band
// around the last centre shifted by the ego-motion, widening with the time
// lost and the ego-motion, and in height with the target's vertical speed
// before the loss) is covered by a row of probe centres spaced
// `probe_step_widths` target widths apart, nearest the predicted centre first
// (more rows, that many heights apart, over the vertical motion):
// each probe evaluates the frozen filter once, and its dense response covers
// every offset around the probe (the KCF response holds all cyclic shifts),
// so the filter itself is a sliding verifier that finds a target the people
// detector misses (small, partly visible, a head). Probes go on until the
// pass reaches `detector.budget_ms`; the next pass continues the row. On one
// pass in `detector.every_passes` the people detector also scans a strip of
// the gate (loss side first) and its boxes become candidates too. Rule 2
// takes the highest response (after re-location, eq. 26-27), rule 1 keeps it
// inside the gate, rule 3 wants it at `accept_threshold` and at
// `accept_relative` x the loss detector's peak and PSR levels on this
// target, and (check_reference) the same fraction of the reference
// snapshot's own peak level under the reference (its PSR at the loss floor). A target found again after a
// while answers its old memory weakly (a new pose), so rule 3 has a colour
// tier: `colour_tier_relative` x the levels (PSR at the loss floor) is
// enough when the candidate's colours are the target's (frozen and as chosen
// at the start) and nearer it than any hard negative (context_colours.hpp:
// the things in view most like the target while it was tracked). Rule 2
// also holds against what was in view while tracking: the memory must
// answer the candidate above anything else it answered then (probed along
// the target's row, impostor_probes places per frame, and at every person
// the presence check's detector finds beside it). It must
// be found again in `confirm_passes` consecutive passes before tracking is
// resumed. Otherwise nothing is adopted: the target is unique. After a
// no_person loss (presence check) the memory is the one from the last
// presence hit and a candidate is adopted only when the people detector also
// finds a person on it (the background the box was on still answers), and
// on the strict rule 3, or on the colour tier only near where the person's
// own walk leads (the walk's gate: the place at the last presence hit moved
// by the person's scene velocity over the last hits for the time since, a
// little wider with that time): the memory is seconds old and the rule-1
// gate wide, and a twin in the target's clothes elsewhere in it passes on
// colour. No impostor tier then.
//
// Not thread safe; runs in the vision worker. Allocation: the HOG pyramid.
#include <array>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry.hpp"
#include "core/message.hpp"
#include "hal/clock.hpp"
#include "redetect/appearance.hpp"
#include "redetect/context_colours.hpp"
#include "redetect/detector.hpp"
#include "redetect/loss_detector.hpp"
#include "redetect/params.hpp"
#include "redetect/presence_check.hpp"
#include "redetect/target_memory.hpp"
#include "redetect/windowed_max.hpp"
#include "track/tracker.hpp"

namespace followd::redetect {

/// A place on the ground in the re-detector's odometry frame (the robot's
/// heading and travel integrated since its start), m.
struct GroundPoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

/// What one search() call did, for metrics and logs.
struct PassReport {
  double ms = 0.0;              ///< the pass's time on the re-detector's clock (or charged by the cost model)
  int candidates = 0;           ///< detector boxes, probe-row centres and the pending one probed
  int detections = 0;           ///< people detector boxes this pass (-1: detector not run)
  double best_peak = 0.0;       ///< highest memory response among them (rule 2)
  double best_psr = 0.0;        ///< its peak-to-sidelobe ratio
  core::Point2 best_center{};   ///< where it is (after re-location)
  double threshold = 0.0;       ///< the rule 3 peak threshold applied
  double psr_threshold = 0.0;   ///< and the PSR threshold
  double reference_peak = 0.0;  ///< the reference snapshot's response at the best (0: not probed)
  double runner_up = 0.0;       ///< best response more than a target width away from the best
  double colour = 0.0;          ///< colour similarity of the best to the frozen snapshot (0: not compared)
  double colour_level = 0.0;    ///< the target's colour similarity to itself between snapshots
  double context = 0.0;         ///< its highest colour similarity to the patches seen beside the target
  bool colour_tier = false;     ///< rule 3 held on the colour tier only
  bool impostor_tier = false;   ///< rule 3 held on the impostor tier only
  bool on_walk = false;         ///< after a no_person loss: the best is in the walk's gate (colour tier)
  bool by_clothes =
      false;  ///< rule 2 held only against rivals in the target's clothes (rules.rule2_by_clothes)
  bool alternative = false;   ///< the candidate judged is not the pass's best (a rival in other clothes)
  bool best_in_gate = false;  ///< rule 1 held for the best
  bool accepted = false;      ///< all rules held (possibly awaiting confirmation)
  int person_check = -1;      ///< after a no_person loss, the detector on the box to adopt: 1 found, 0 not
  double size_ratio = 0.0;    ///< a candidate's height within [1/r, r] x the memory's this pass
  /// The best lies on the ground behind the target's last place, against her walk (rules.walk_back_m):
  /// the colour and impostor tiers do not hold for it.
  bool against_walk = false;
  double walk_along_m = 0.0;  ///< how far ahead of her last place along her walk it stands, m (0: unknown)
  /// The candidate awaiting confirmation, over its passes (rules.walk_confirm_s): how long they span, s
  /// (0: not followed), its velocity across the line of sight on the ground, m/s, and that velocity's
  /// component along her walk; `against_motion`: refused on them (no tier holds).
  double motion_span_s = 0.0;
  GroundPoint motion_velocity{};
  double motion_along_m_s = 0.0;
  bool against_motion = false;
  cv::Rect strip;  ///< the detection region of this pass
  /// The expected time of the strip this detector pass was to scan (its
  /// running cost estimate): when it did not fit the budget, `strip` stays
  /// empty. 0: no strip to scan (the gate off the image) or no detector pass.
  double strip_expected_ms = 0.0;
};

/// How far away a person whose box is `h` px tall stands (pinhole, Z = fy x
/// H / h): with it the search's size range after a loss widens as far as a
/// person walking since the last sighting can have changed size
/// (Redetector::search_size_ratio). Without it the range stays fixed.
///
/// With the horizontal focal length too (fx_px, frame_width_px > 0) a box
/// and the robot's heading and travel give the person's place on the ground
/// (Redetector::ground_of): the target's walk before a loss and where a
/// candidate stands against it (rules.walk_back_m).
struct DepthModel {
  double fy_px = 0.0;            ///< focal length in px at frame_height_px (frames of another size scale it)
  double frame_height_px = 0.0;  ///< the camera's frame height fy_px is for
  double person_height_m = 0.0;  ///< assumed person height H
  double fx_px = 0.0;            ///< horizontal focal length in px at frame_width_px (0: bearings unknown)
  double frame_width_px = 0.0;   ///< the camera's frame width fx_px is for
};

/// Charges a pass's work by a fixed model instead of the wall clock, so that
/// what a pass does (how many probes, which detector strips) does not depend
/// on the machine's load: the long-term eval's reproducible mode. The daemon
/// leaves it unset and plans with measured times.
class PassCostModel {
 public:
  virtual ~PassCostModel() = default;
  /// One evaluation of a memorised filter.
  [[nodiscard]] virtual double probe_ms() const = 0;
  /// One people-detector call on `region`.
  [[nodiscard]] virtual double detect_ms(const SearchRegion& region) const = 0;
};

/// How the memory answers at one place: rules 1 and 3 of a candidate there
/// (diagnostics: what the re-detector would say about the true target).
struct Assessment {
  double peak = 0.0;  ///< frozen memory's response after re-location (eq. 26-27)
  double psr = 0.0;
  core::Point2 center{};        ///< re-located centre
  double reference_peak = 0.0;  ///< the reference snapshot's response there
  double reference_psr = 0.0;
  double colour = 0.0;  ///< colour similarity to the frozen snapshot
  /// colour, when both signatures had colours (what likeness_to_clothes()
  /// gives while lost, so rule 2 by the clothes need not compute it again);
  /// nullopt when not compared.
  std::optional<double> likeness;
  double start_colour = 0.0;  ///< colour similarity to the target as chosen at the start
  double context = 0.0;       ///< highest colour similarity to the patches seen beside the target
  bool in_gate = false;       ///< rule 1
  bool rule3 = false;         ///< rule 3 held (strictly or on the colour tier)
  bool colour_tier = false;   ///< rule 3 held on the colour tier only
  /// The colours vouch for it as the colour tier wants them (the target's,
  /// now and at the start, nearer it than any hard negative), whichever of
  /// the tiers held: with rule 3 held, rule 2 may judge it by the clothes.
  bool clothes_vouch = false;
  bool impostor_tier = false;  ///< rule 3 held on the impostor tier only
  bool on_walk = false;        ///< after a no_person loss: in the walk's gate (the colour tier may hold)
  /// On the ground behind the target's last place against her walk (rules.walk_back_m): no tier holds.
  bool against_walk = false;
  std::optional<double>
      walk_along_m;         ///< how far ahead of her last place along her walk, m (nullopt: unknown)
  bool by_clothes = false;  ///< rule 2 in view held only against what was in the target's clothes
};

class Redetector {
 public:
  /// `clock` times the search passes and the presence checks (without a
  /// cost model, the measured times plan what a pass does); it must outlive
  /// the re-detector. Tests step one to make a pass's time exact.
  Redetector(const RedetectParams& params, Detector& detector, Appearance& appearance,
             const hal::Clock& clock = hal::monotonic_system_clock());

  /// A new target: forgets the memory and starts tracking state.
  void start(const cv::Mat& frame, const core::Box& box);
  /// Call on every frame the tracker ran, with its result. Decides the loss,
  /// feeds the memory with confident frames; on loss freezes the memory.
  /// `now_s`: the frame's time; with it the presence check (people detector
  /// on the box, presence_check.hpp) runs too, without it only the response.
  /// `heading_px`: the robot's heading as the horizontal scene shift it
  /// causes in the image (fx x heading in rad, CCW positive, any fixed
  /// origin; 0 when unknown): its change from the last presence hit to the
  /// loss moves the gate after a no_person loss (search_gate()).
  /// `travel_m`: the distance the robot has driven (odometry, any origin;
  /// nullopt: unknown): with the heading it lets the presence check see a
  /// box stalled on something still (PresenceCheck's stall).
  LossVerdict on_tracking(const cv::Mat& frame, const track::TrackResult& result,
                          std::optional<double> now_s = std::nullopt, double heading_px = 0.0,
                          std::optional<double> travel_m = std::nullopt);
  /// Scale re-anchor (presence_check.hpp): after on_tracking, the box the
  /// tracker should continue from when the people detector has consistently
  /// found the person at another height than the box's (the box's centre,
  /// the detector's height, the aspect kept); once, then nullopt.
  [[nodiscard]] std::optional<core::Box> take_rescale() noexcept;
  /// The tracker was resized to `box` (continues the loss judgement from it).
  void rescaled(const core::Box& box) noexcept;
  /// Declares the target lost now (e.g. the guider's own decision).
  void declare_lost(cv::Size frame_size);
  /// One detection pass while lost. `seconds_lost` since the loss; `ego_px`:
  /// horizontal image shift of the scene caused by the robot's own rotation
  /// since the loss (positive: scene moved right, i.e. robot turned left),
  /// 0 when unknown. `travel_m`: the distance the robot has driven (odometry
  /// as on_tracking()'s; nullopt: unknown, the robot taken to stand where it
  /// stood at the loss): with the rotation it moves the robot's place, so a
  /// candidate's place on the ground is in the frame of the target's walk
  /// while the search drives (rules.walk_back_m, walk_confirm_s). Returns the
  /// re-located box after the tracker was resumed on it with the memorised
  /// model; nullopt: keep searching.
  std::optional<core::Box> search(const cv::Mat& frame, double seconds_lost, double ego_px = 0.0,
                                  std::optional<double> travel_m = std::nullopt);

  [[nodiscard]] bool lost() const noexcept { return lost_; }
  /// Side where the target was last seen going (for the active search).
  [[nodiscard]] core::Side search_side() const noexcept { return side_; }
  /// Last confident box before the loss.
  [[nodiscard]] const core::Box& last_box() const noexcept { return last_box_; }
  [[nodiscard]] const PassReport& last_pass() const noexcept { return pass_; }
  /// The centre of the candidate awaiting confirmation (accepted by the
  /// last pass, confirm_passes and a sweep of the gate not yet complete),
  /// in the last searched frame's pixels; nullopt when none.
  [[nodiscard]] std::optional<core::Point2> pending_center() const noexcept {
    return pending_ ? std::optional<core::Point2>(pending_->center) : std::nullopt;
  }
  /// The people detector's boxes of the last pass that ran it (last_pass().detections >= 0).
  [[nodiscard]] const std::vector<Detection>& last_detections() const noexcept { return detections_; }
  [[nodiscard]] const TargetMemory& memory() const noexcept { return memory_; }
  [[nodiscard]] const PresenceCheck& presence() const noexcept { return presence_; }
  /// The highest answer of the reference snapshot away from the tracked
  /// target so far (the impostor tier's bar; 0: none yet).
  [[nodiscard]] double impostor_level() const noexcept { return impostor_level_; }
  /// The highest answer of the memory (the newest snapshot) away from the
  /// tracked target in the last rules.impostor_window_s of tracking (frozen
  /// at the loss): a candidate must beat it by rule 2's margin.
  [[nodiscard]] double memory_impostor_level() const noexcept { return memory_bar_.level; }
  /// The same over the answers in the target's clothes only (rules.rule2_by_clothes):
  /// a candidate on the colour tier must beat this one.
  [[nodiscard]] double memory_alike_impostor_level() const noexcept { return alike_bar_.level; }

  /// The camera and person height that turn a box height into a distance
  /// (search_size_ratio()); throws std::invalid_argument unless fy_px,
  /// frame_height_px and person_height_m are > 0 and fx_px and
  /// frame_width_px both > 0 or both 0.
  void set_depth_model(const DepthModel& depth);
  /// Where a person whose box is `box` on frames `frame` in size stands on
  /// the ground, seen from `robot` with the heading `heading_px` (as
  /// on_tracking()'s): ahead at the box height's distance, sideways by the
  /// centre's bearing. nullopt without a depth model with bearings.
  [[nodiscard]] std::optional<GroundPoint> ground_of(const core::Box& box, cv::Size frame, double heading_px,
                                                     GroundPoint robot) const noexcept;
  /// How far ahead a person whose box is `box` on frames `frame` in size
  /// stands (Z = fy x H / h); nullopt without a depth model.
  [[nodiscard]] std::optional<double> distance_of(const core::Box& box, cv::Size frame) const noexcept;
  /// The target's walk on the ground at the last presence hit (m/s, over
  /// rules.track_velocity_window_s; nullopt: not known).
  [[nodiscard]] std::optional<GroundPoint> ground_walk() const noexcept { return ground_walk_; }
  /// The candidates' height range of a search pass `seconds_lost` after the
  /// loss on frames `frame_rows` tall: [1/r, r] x the memory's height. The
  /// presence check's rules.max_size_ratio, widened (with a depth model) to
  /// (d + v t) / d: the size change of a person at the distance d where it
  /// was last seen (the box at the loss; after a no_person loss the last
  /// presence hit) walking away at v = rules.search_walk_speed_m_s for the t
  /// seconds since, and the same ratio nearer; at most
  /// rules.search_max_size_ratio. Both the people detector's scale range
  /// (SearchRegion::size_ratio) and the size filter on its boxes use it.
  [[nodiscard]] double search_size_ratio(double seconds_lost, int frame_rows) const noexcept;

  /// Plans passes with `model`'s costs instead of the times measured on the
  /// clock (nullptr: the clock). The model must outlive the re-detector.
  void set_cost_model(const PassCostModel* model) noexcept {
    cost_model_ = model;
    presence_.set_cost_model(model);
  }
  /// Rules 1 and 3 for a candidate at `c` on `frame` now (no state changes;
  /// for diagnostics and tests). Meaningful only while lost().
  [[nodiscard]] Assessment assess(const cv::Mat& frame, core::Point2 c, double seconds_lost,
                                  double ego_px = 0.0) const;

  /// Rule 1 gate radius (eq. 23) in px for a target `h_px` tall.
  [[nodiscard]] double gate_radius_px(double h_px, double seconds_lost, double ego_px) const noexcept;
  /// Rule 1's gate for a search pass `seconds_lost` after the loss with the
  /// scene shifted by `ego_px` since then: the last box's centre moved by
  /// the ego-motion, the radius of gate_radius_px(). After a no_person loss
  /// the box was on background for the whole miss run, so the gate is
  /// centred on the box at the last presence hit (where the person was),
  /// moved by the ego-motion since that hit and widened by the time since it.
  struct Gate {
    core::Point2 center{};
    double radius_px = 0.0;
  };
  [[nodiscard]] Gate search_gate(double seconds_lost, double ego_px) const noexcept;
  /// After a no_person loss, where the person's own walk leads: the place at
  /// the last presence hit moved by the robot's rotation since and by the
  /// person's scene velocity at the hits for the time since, and the
  /// horizontal half-width around it (rules.track_gate_*); the colour tier
  /// holds only inside it. nullopt: not after a no_person loss (no hit).
  [[nodiscard]] std::optional<Gate> walk_gate(double seconds_lost, double ego_px) const noexcept;

 private:
  struct Scored {
    core::Point2 center;
    double peak = 0.0;
    double psr = 0.0;
    double h_px = 0.0;  ///< the target height the sample was scaled for (the memory's or a detection's)
  };
  /// What judging a search pass's candidates needs to know of the pass.
  struct PassContext {
    double seconds_lost = 0.0;
    double ego_px = 0.0;
    core::Point2 predicted{};       ///< rule 1's gate: its centre
    double radius = 0.0;            ///< and radius
    double h = 0.0;                 ///< the memory's height
    double weakest_peak = 0.0;      ///< the weakest peak rule 3 can take (before its probes are spent)
    double reference_probes = 0.0;  ///< probes rule 3 spends on the reference
    double relocation_probes = 0.0;
    double budget_ms = 0.0;
    bool on_own_trail = false;  ///< the pass's best continues the best's trail (rules.unique_own_trail)
    double runner_up = 0.0;     ///< the highest response elsewhere than the pass's best
  };
  /// Rule 2's (and with it rule 3's) verdict on a pass (judge_on_rule2()).
  struct Rule2Verdict {
    Scored candidate{};        ///< the one judged: the pass's best, or an alternative to it
    Assessment a{};            ///< rule 3's figures for it (when judged)
    bool judged = false;       ///< rule 3 ran on it
    bool accepted = false;     ///< rules 1-3 held
    bool by_clothes = false;   ///< rule 2 held only against rivals in the target's clothes
    bool alternative = false;  ///< the candidate is not the pass's best (the best was in other clothes)
  };
  /// A bar of rule 2 in view: the highest answer of the memory (the newest
  /// snapshot) away from the tracked target over the last
  /// rules.impostor_window_s of tracking, frozen at the loss.
  struct ImpostorBar {
    WindowedMax window;   ///< the answers by the frames' time
    double level = 0.0;   ///< the window's maximum at the last tracked frame
    double at_hit = 0.0;  ///< level at the last presence hit (the bar after a no_person loss)
    void reset(double window_s) noexcept {
      window.reset(window_s);
      level = at_hit = 0.0;
    }
  };
  void on_loss(cv::Size frame_size);
  /// The presence check on a tracked frame; true when it declares the
  /// target absent. A hit marks the memory and levels as the person's.
  bool presence_changes_verdict(const cv::Mat& frame, const core::Box& box, double now_s,
                                std::optional<EgoMotion> ego);
  /// After a no_person loss: the memory and levels from the last presence
  /// hit, the search side from it (side_at_last_hit()), and adoption only
  /// of a box the people detector confirms.
  void after_loss(LossCause cause, cv::Size frame_size);
  /// Whether a box about to be adopted may be: after a no_person loss only
  /// when the people detector finds the person on it (one detector call).
  bool person_confirms(const cv::Mat& frame, const core::Box& box);
  void plan_strips(cv::Size frame, core::Point2 gate_center, double radius, double h_px);
  void plan_probes(cv::Size frame, core::Point2 gate_center, double radius);
  /// The heights of the probe grid's rows (probe_rows_).
  void plan_probe_rows(cv::Size frame, double center_y);
  /// The smoothed image velocity of the tracked box (side of the loss, gate),
  /// and its scene velocity (less the robot's rotation).
  void follow_motion(const core::Box& box) noexcept;
  /// The side to search after a no_person loss: by the target's scene motion
  /// and place at the last presence hit (the box slid on background after
  /// it: the pillar scenario turned right, toward the box's drift on the
  /// pillar, while the person walked on to the left).
  [[nodiscard]] core::Side side_at_last_hit(cv::Size frame_size) const noexcept;
  /// How far the target may move vertically in `passes` search passes at
  /// the vertical speed it had before the loss, less a walker's bob
  /// (gate_motion_gain, gate_motion_floor), px.
  [[nodiscard]] double vertical_motion_px(std::int64_t passes) const noexcept;
  /// Rule 1's vertical extent around the predicted centre, px: flat (people
  /// walk on the ground), plus the target's own vertical motion on the side
  /// it was moving to.
  struct GateHeight {
    double above = 0.0;
    double below = 0.0;
  };
  [[nodiscard]] GateHeight gate_height_px(double radius) const noexcept;
  /// One probe at `c` for a target `h_px` tall; the centre moved onto the response peak.
  [[nodiscard]] Scored probe_once(const cv::Mat& frame, core::Point2 c, double h_px) const;
  /// Eq. 26-27 at the height `first` was probed for.
  [[nodiscard]] Scored relocate(const cv::Mat& frame, const Scored& first) const;
  /// The box of a candidate: its centre and height, the memory's aspect.
  [[nodiscard]] core::Box candidate_box(const Scored& s) const noexcept;
  /// Rule 1 (eq. 23) for a centre, with the gate of this pass.
  [[nodiscard]] bool in_gate(core::Point2 c, core::Point2 predicted, double radius) const noexcept;
  /// Rule 3 is relative to how this target answers its memory: false while
  /// the memory's levels (reference, colour) are not learnt yet, i.e. fewer
  /// than two confident snapshots (a loss right after the start).
  [[nodiscard]] bool levels_learnt() const noexcept;
  /// Running mean of the peak and PSR of the confident frames since start():
  /// the levels of a target lost before the memory's and the loss
  /// detector's are learnt (rules.early_levels).
  void learn_early_levels(const track::TrackResult& r, bool confident) noexcept;
  /// Probes the reference and the newest snapshot along the tracked
  /// target's row away from it (rules.impostor_probes places per frame): the
  /// highest answers of anything else in view, the impostor tier's bar and
  /// every candidate's.
  void observe_impostors(const cv::Mat& frame, const core::Box& box);
  /// The same at every person the presence check's detector found beside the
  /// target on this frame (rules.impostor_people): the neighbour right beside
  /// or behind the target, whom observe_impostors() keeps off.
  void observe_people(const cv::Mat& frame, const core::Box& box);
  /// Probes the reference and the newest snapshot at `at` for a target like
  /// `box`: the impostor levels (the newest's by the frame's time). A peak
  /// that lies on the target (`box`) is the target's own answer, not counted.
  void observe_impostor_at(const cv::Mat& frame, const core::Box& box, core::Point2 at);
  [[nodiscard]] bool early_levels() const noexcept;
  /// The memory's levels (reference response, colour), or the early ones.
  [[nodiscard]] double reference_peak_level() const noexcept;
  [[nodiscard]] double reference_psr_level() const noexcept;
  [[nodiscard]] double colour_level() const noexcept;
  /// The levels rule 3 is relative to: how the target answered the memory
  /// while tracked (peak and PSR).
  [[nodiscard]] double peak_level() const noexcept;
  [[nodiscard]] double psr_level() const noexcept;
  /// The strict rule 3 thresholds (eq. 25) on the frozen memory's peak and PSR.
  [[nodiscard]] double peak_threshold() const noexcept;
  [[nodiscard]] double psr_threshold() const noexcept;
  /// Rule 3 (eq. 25) for the re-located candidate `s`: its response under the
  /// frozen memory and the reference, and its colour, either all at the strict
  /// fractions of the target's levels, or (colour tier) the response at a
  /// lower fraction when the colour is close to the target's and nearer it
  /// than to anything seen beside the target. Fills the figures into `a`.
  /// After a no_person loss the colour tier holds only in the walk's gate
  /// (walk_gate(), for a pass `seconds_lost` after the loss, `ego_px`).
  [[nodiscard]] bool rule3(const cv::Mat& frame, const Scored& s, double seconds_lost, double ego_px,
                           Assessment& a) const;
  /// rule3() for a candidate of a search pass, its reference probe charged.
  [[nodiscard]] bool judge_rule3(const cv::Mat& frame, const Scored& c, const PassContext& pass,
                                 Assessment& a);
  /// Rules 2 and 3 for the pass's (re-located) best: against every response
  /// elsewhere, or (rules.rule2_by_clothes) on the colour tier against the
  /// rivals in the target's clothes only; and when it is not accepted, the
  /// rivals in other clothes (judge_beside_rival()).
  [[nodiscard]] Rule2Verdict judge_on_rule2(const cv::Mat& frame, const Scored& best,
                                            const PassContext& pass);
  /// The best not accepted (rules.rule2_by_clothes): the best and the
  /// strongest candidate more than a width from it are looked at; one whose
  /// clothes tell it from the target is marked for the passes to come, and
  /// the other is judged on the colour tier against the rivals in the
  /// target's clothes only. `best_r3`: rule 3 held for the best.
  void judge_beside_rival(const cv::Mat& frame, const Scored& best, bool best_r3, const PassContext& pass,
                          Rule2Verdict& v);
  /// The highest response of the recent passes elsewhere than `c` (rule 2
  /// over the passes); `own_trail`: not counting the best's trail;
  /// `by_clothes`: nor the rivals whose clothes told them from the target.
  [[nodiscard]] double elsewhere_than(const Scored& c, const PassContext& pass, bool own_trail,
                                      bool by_clothes) const noexcept;
  /// Marks this pass's responses at `c` as a rival in other clothes (Seen::other_clothes).
  void mark_other_clothes(const Scored& c, const PassContext& pass) noexcept;
  /// The pass report's figures of the candidate `s` (rule 1 with the pass's gate).
  void report_best(const Scored& s, const PassContext& pass) noexcept;
  /// The target's clothes that rule 2 by the clothes compares rivals with:
  /// the target's latest sight. While tracked that is the box on this frame
  /// (the rival in the same light at the same moment); while lost the frozen
  /// snapshot (the last confident sight, the colours rule 3's colour tier
  /// compares a candidate with, whose bar clothes_tell_apart() applies).
  [[nodiscard]] const ColourSignature& target_clothes(const cv::Mat& frame);
  /// The colour similarity of `box` on `frame` to target_clothes(); nullopt
  /// when either has no colours (off the image).
  [[nodiscard]] std::optional<double> likeness_to_clothes(const cv::Mat& frame, const core::Box& box);
  /// Whether a rival `likeness` to the target's clothes tells it from the
  /// target: under the colour tier's colour bar (false when not compared, or
  /// while the colour level is not learnt or the tier is off). Callers use it
  /// only under rules.rule2_by_clothes.
  [[nodiscard]] bool clothes_tell_apart(std::optional<double> likeness) const noexcept;
  /// This search pass's time: measured since its start, or charged by the cost model.
  [[nodiscard]] double pass_elapsed_ms() const noexcept;
  /// Charges `n` probes to the pass under the cost model.
  void charge_probes(double n) noexcept;

  RedetectParams params_;
  std::optional<DepthModel> depth_;  ///< set_depth_model()
  Detector& detector_;
  Appearance& appearance_;
  const hal::Clock& clock_;  ///< times the passes (pass_elapsed_ms()) unless a cost model charges them
  LossDetector loss_;
  PresenceCheck presence_;
  TargetMemory memory_;
  ContextColours context_;             ///< hard negatives for the colour tier of rule 3
  ContextColours person_context_;      ///< context_ at the last presence hit (after_loss() after no_person)
  std::int64_t confident_frames_ = 0;  ///< since start(): paces the colour observations like the snapshots
  /// The colours of the target as chosen at start() (the user's or the
  /// detector's box), and the running mean of the tracked target's
  /// similarity to them: the colour tier's reference, which a memory that
  /// drifted onto someone else cannot move.
  ColourSignature start_colour_;
  double start_colour_level_ = 0.0;
  std::int64_t start_colour_updates_ = 0;

  bool lost_ = false;
  core::Side side_ = core::Side::kUnknown;
  core::Box last_box_{};              ///< last box of a non-lost frame
  core::Box memory_box_{};            ///< target size at the frozen snapshot
  double velocity_x_px_ = 0.0;        ///< smoothed horizontal image velocity, px/frame
  double velocity_y_px_ = 0.0;        ///< and vertical (the gate's vertical growth)
  double scene_velocity_x_px_ = 0.0;  ///< velocity_x_px_ less the heading's shift: the target's own motion
  std::optional<double> motion_heading_px_;  ///< the heading at follow_motion()'s last box
  double hit_scene_velocity_x_px_ = 0.0;     ///< scene_velocity_x_px_ at the last presence hit
  double memory_peak_ = 0.0;     ///< the loss detector's peak level at the loss (rule 3 reference)
  double memory_psr_ = 0.0;      ///< and its PSR level
  double impostor_level_ = 0.0;  ///< observe_impostors()
  ImpostorBar memory_bar_;       ///< the same for the newest snapshot, windowed: every candidate's bar
  ImpostorBar alike_bar_;        ///< over the answers in the target's clothes (rules.rule2_by_clothes)
  std::int64_t impostor_next_ = 0;
  std::optional<ColourSignature> tracked_colour_;  ///< the box's on the frame on_tracking() judges (once)
  bool people_checked_ = false;  ///< the presence check ran on the frame on_tracking() is judging
  double early_peak_ = 0.0;      ///< learn_early_levels()
  double early_psr_ = 0.0;
  std::int64_t early_frames_ = 0;
  double person_peak_level_ = 0.0;      ///< the loss detector's peak level at the last presence hit
  double person_psr_level_ = 0.0;       ///< and its PSR level
  double person_impostor_level_ = 0.0;  ///< impostor_level_ at the last presence hit
  bool require_person_ = false;         ///< lost by no_person: adopt only what the detector confirms
  /// Where and when a tracked frame was, for the gate after a no_person loss.
  struct Sighting {
    core::Box box{};
    double t_s = 0.0;
    double heading_px = 0.0;
    GroundPoint robot{};                ///< the robot's place in odometry (robot_)
    std::optional<GroundPoint> ground;  ///< the box's place on the ground (ground_of())
    /// The centre's x less the robot's heading: still for a still person.
    [[nodiscard]] double scene_x() const noexcept { return box.center().x_px - heading_px; }
  };
  Sighting tracked_{};                ///< the frame on_tracking() is judging
  std::optional<Sighting> last_hit_;  ///< the last presence hit (the person on the box)
  /// The recent presence hits (a ring, newest at hit_count_ - 1), for the
  /// person's walk: its scene velocity, px/s, over rules.track_velocity_window_s.
  std::array<Sighting, 64> hits_{};
  std::size_t hit_count_ = 0;
  double walk_velocity_px_s_ = 0.0;
  std::optional<GroundPoint> ground_walk_;  ///< the walk on the ground over the same hits, m/s
  void learn_walk() noexcept;
  /// The robot's place integrated from the travel and heading on_tracking() is given.
  GroundPoint robot_{};
  std::optional<double> robot_travel_m_;  ///< the travel at the last integration
  void follow_robot(cv::Size frame, double heading_px, std::optional<double> travel_m) noexcept;
  /// How far candidate `s` stands on the ground ahead of the target's last
  /// place along her walk (negative: behind), searched `ego_px` after the
  /// loss; nullopt when the walk or the place is not known or the walk is
  /// slower than rules.walk_min_speed_m_s.
  [[nodiscard]] std::optional<double> along_walk(const cv::Mat& frame, const Scored& s,
                                                 double ego_px) const noexcept;
  /// fx_px and fy_px of the depth model for frames `frame` in size.
  [[nodiscard]] double fx_for(cv::Size frame) const noexcept;
  Sighting at_loss_{};                ///< the frame of the loss
  std::optional<core::Box> rescale_;  ///< scale re-anchor not yet taken
  std::vector<cv::Rect> strips_;      ///< detection regions still to scan this round
  std::size_t next_strip_ = 0;
  /// Probe grid (rows nearest the predicted centre first, each row nearest
  /// first) still to probe.
  std::vector<core::Point2> probes_;
  std::vector<double> probe_rows_;
  std::size_t next_probe_ = 0;
  /// Running mean and mean deviation of a cost; bound() is what the pass
  /// plans with, so that a loaded machine's spread stays inside the budget.
  struct Cost {
    double mean = 0.0;
    double deviation = 0.0;
    void add(double v) noexcept;
    [[nodiscard]] double bound() const noexcept { return mean + 2.0 * deviation; }
  };
  const PassCostModel* cost_model_ = nullptr;
  core::Timestamp pass_start_{};  ///< this pass's start on clock_ (pass_elapsed_ms())
  double charged_ms_ = 0.0;       ///< this pass's cost under cost_model_
  Cost probe_ms_;                 ///< one probe's time (plans how many fit a pass)
  Cost detector_ms_per_work_;     ///< the detector's time per unit of Detector::work() (search())
  std::int64_t passes_ = 0;
  std::vector<Scored> scored_;
  /// Responses of the recent passes for rule 2, centres in scene coordinates
  /// (image x minus the ego-motion at that pass, so a still scene stays put).
  struct Seen {
    double scene_x = 0.0;
    double y = 0.0;
    double peak = 0.0;
    double seconds = 0.0;        ///< seconds_lost of the pass
    std::int64_t pass = 0;       ///< the pass's number since the loss (passes_)
    bool other_clothes = false;  ///< on a candidate whose clothes tell it from the target (rule2_by_clothes)
  };
  std::vector<Seen> seen_;
  double strip_width_px_ = 0.0;    ///< adapted to keep a pass within the budget
  std::optional<Scored> pending_;  ///< accepted, awaiting confirmation (centre and height)
  /// The pending candidate's sightings over its confirming passes (rules.walk_confirm_s): the pass's
  /// time (seconds lost), the robot's place, the bearing of the line of sight to the candidate (rad,
  /// in odometry) and its length by the box height.
  struct Sight {
    double t_s = 0.0;
    GroundPoint robot{};
    double bearing_rad = 0.0;
    double range_m = 0.0;
  };
  std::vector<Sight> pending_sights_;
  /// Records the pending candidate `s` seen on this pass (nothing without a depth model with bearings).
  void sight_pending(const cv::Mat& frame, const Scored& s, double seconds_lost, double ego_px);
  /// What the pending candidate's motion over its sightings says (rules.walk_confirm_s).
  struct MotionVerdict {
    bool applies = false;  ///< her walk and the candidate's bearings are known: the span is needed
    bool judged = false;   ///< the sightings span walk_confirm_s: the motion was judged
    bool against = false;  ///< judged not hers
    double span_s = 0.0;
    GroundPoint velocity{};  ///< across the line of sight, m/s
    double along_m_s = 0.0;  ///< its component along her walk
  };
  [[nodiscard]] MotionVerdict judge_motion(double seconds_lost) const noexcept;
  /// The time of the last loss's frame whose re-acquisition made her walk before it stale for
  /// rules.walk_back_m (her place since is not known); the walk is still the one judge_motion()
  /// compares a candidate's motion with, as old as it is.
  std::optional<double> walk_stale_since_s_;
  /// The best of each recent pass, while each lies within confirm_px
  /// heights of the one before (scene coordinates, as seen_): one object's
  /// trail, which rule 2 does not count as elsewhere (rules.unique_own_trail).
  struct TrailPoint {
    double scene_x = 0.0;
    double y = 0.0;
    std::int64_t pass = 0;
  };
  std::vector<TrailPoint> trail_;
  /// Whether `e` lies on the trail: recorded in one of its passes, near
  /// where the trail was then.
  [[nodiscard]] bool on_trail(const Seen& e) const noexcept;
  /// Whether `c` continues the trail: the last pass's point lies within
  /// confirm_px heights of it (scene coordinates; rules.unique_own_trail).
  [[nodiscard]] bool continues_trail(const Scored& c, const PassContext& pass) const noexcept;
  int confirmations_ = 0;
  std::size_t row_probes_ = 0;           ///< probe-row probes since the start
  std::size_t pending_since_probe_ = 0;  ///< row_probes_ when the pending candidate appeared
  std::size_t pending_row_ = 0;          ///< the row's length then: probes for one sweep of the gate
  std::vector<Detection> detections_;
  PassReport pass_;
};

}  // namespace followd::redetect
