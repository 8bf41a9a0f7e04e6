// SPDX-License-Identifier: Apache-2.0
#include "redetect/redetector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace followd::redetect {

namespace {
constexpr std::size_t kSeenCapacity = 512;   ///< rule 2 history bound (no allocation while searching)
constexpr std::size_t kSightCapacity = 256;  ///< a pending candidate's sightings (8.5 s of passes at 30 fps)

/// The search side for a target last at image x moving at `velocity_x_px`
/// per frame: near an edge the position decides; in the middle, the motion;
/// standing still, the half it was in.
core::Side side_of_motion(double x, double velocity_x_px, cv::Size frame_size) noexcept {
  const double w = static_cast<double>(frame_size.width);
  if (x < 0.25 * w) return core::Side::kLeft;
  if (x > 0.75 * w) return core::Side::kRight;
  if (std::abs(velocity_x_px) > 0.5) return velocity_x_px < 0.0 ? core::Side::kLeft : core::Side::kRight;
  return x < 0.5 * w ? core::Side::kLeft : core::Side::kRight;
}

double distance_px(core::Point2 a, core::Point2 b) noexcept {
  return std::hypot(a.x_px - b.x_px, a.y_px - b.y_px);
}

}  // namespace

Redetector::Redetector(const RedetectParams& params, Detector& detector, Appearance& appearance,
                       const hal::Clock& clock)
    : params_(params),
      detector_(detector),
      appearance_(appearance),
      clock_(clock),
      loss_(params.loss),
      presence_(params.loss, detector, clock),
      memory_(params.memory, appearance) {
  seen_.reserve(kSeenCapacity);
  trail_.reserve(kSeenCapacity);
  pending_sights_.reserve(kSightCapacity);
}

void Redetector::start(const cv::Mat& frame, const core::Box& box) {
  memory_.clear();
  context_.clear();
  person_context_.clear();
  confident_frames_ = 0;
  start_colour_ = ColourSignature::of(frame, box);
  start_colour_level_ = 0.0;
  start_colour_updates_ = 0;
  loss_.reset();
  presence_.reset();
  lost_ = false;
  side_ = core::Side::kUnknown;
  last_box_ = memory_box_ = box;
  velocity_x_px_ = velocity_y_px_ = 0.0;
  scene_velocity_x_px_ = hit_scene_velocity_x_px_ = 0.0;
  motion_heading_px_.reset();
  strips_.clear();
  probes_.clear();
  pending_.reset();
  memory_peak_ = memory_psr_ = 0.0;
  early_peak_ = early_psr_ = 0.0;
  early_frames_ = 0;
  impostor_level_ = 0.0;
  memory_bar_.reset(params_.rules.impostor_window_s);
  alike_bar_.reset(params_.rules.impostor_window_s);
  impostor_next_ = 0;
  person_peak_level_ = person_psr_level_ = 0.0;
  person_impostor_level_ = 0.0;
  require_person_ = false;
  last_hit_.reset();
  hit_count_ = 0;
  walk_velocity_px_s_ = 0.0;
  ground_walk_.reset();
  walk_stale_since_s_.reset();
  robot_ = {};
  robot_travel_m_.reset();
  rescale_.reset();
  // The initial box is the user's (or the detector's) choice: trusted.
  memory_.observe(frame, box, true);
}

LossVerdict Redetector::on_tracking(const cv::Mat& frame, const track::TrackResult& result,
                                    std::optional<double> now_s, double heading_px,
                                    std::optional<double> travel_m) {
  if (lost_) return {true, false, LossCause::kNone};
  follow_robot(frame.size(), heading_px, travel_m);
  tracked_ = {result.box, now_s.value_or(0.0), heading_px, robot_,
              ground_of(result.box, frame.size(), heading_px, robot_)};
  tracked_colour_.reset();
  people_checked_ = false;
  // The heading is known only with odometry (travel_m given): a video's is 0.
  LossVerdict v =
      loss_.update(result, frame.size(), travel_m ? std::optional<double>(heading_px) : std::nullopt);
  // A lock on background answers as strongly as the target: the people
  // detector decides (presence_check.hpp).
  if (!v.lost && now_s &&
      presence_changes_verdict(frame, result.box, *now_s,
                               travel_m ? std::optional<EgoMotion>({heading_px, *travel_m}) : std::nullopt))
    v = {true, false, LossCause::kNoPerson};
  if (v.lost) {
    // The side is judged on where the target was heading and where it was
    // last seen, so a box that left the image counts too.
    if (v.cause == LossCause::kLeftImage && result.box.valid()) follow_motion(result.box);
    on_loss(frame.size());
    after_loss(v.cause, frame.size());
    return v;
  }
  follow_motion(result.box);
  learn_early_levels(result, v.confident);
  last_box_ = result.box;
  memory_.observe(frame, result.box, v.confident);
  if (v.confident) {
    observe_impostors(frame, result.box);
    if (people_checked_) observe_people(frame, result.box);
  }
  memory_bar_.level = memory_bar_.window.max(tracked_.t_s);
  alike_bar_.level = alike_bar_.window.max(tracked_.t_s);
  if (v.confident && confident_frames_++ % std::max<std::int64_t>(1, params_.memory.snapshot_every) == 0) {
    const ColourSignature& colour = target_clothes(frame);
    context_.observe(frame, result.box, colour);
    if (colour.valid() && start_colour_.valid()) {
      ++start_colour_updates_;
      const double rate = std::max(0.1, 1.0 / static_cast<double>(start_colour_updates_));
      start_colour_level_ += rate * (colour.similarity(start_colour_) - start_colour_level_);
    }
  }
  return v;
}

void Redetector::observe_impostors(const cv::Mat& frame, const core::Box& box) {
  const std::int64_t n = params_.rules.impostor_probes;
  if (n <= 0 || !memory_.has_reference()) return;
  // Centres a window width apart along the target's row (a probe's dense
  // response covers +-1.25 widths around it), none whose window reaches
  // the target; `n` of them per frame, round the row, each probed with the
  // reference (the impostor tier's bar) and the newest snapshot (every
  // candidate's bar, rule3()).
  const double w = box.w_px;
  const double step = 1.25 * w;
  const double keep_off = 2.0 * w;  // window half (1.25) + target half (0.5) + margin
  const core::Point2 target = box.center();
  const auto count = static_cast<std::int64_t>(std::floor(static_cast<double>(frame.cols) / step)) + 1;
  for (std::int64_t probed = 0, tried = 0; probed < n && tried < count; ++tried) {
    const core::Point2 at{0.5 * step + static_cast<double>(impostor_next_++ % count) * step, target.y_px};
    if (std::abs(at.x_px - target.x_px) < keep_off) continue;
    observe_impostor_at(frame, box, at);
    ++probed;
  }
}

void Redetector::observe_people(const cv::Mat& frame, const core::Box& box) {
  if (!params_.rules.impostor_people || params_.rules.impostor_probes <= 0 || !memory_.has_reference())
    return;
  const std::vector<Detection>& people = presence_.people();
  const Detection* person = presence_.person_on(box, people);
  for (const auto& d : people) {
    if (&d == person) continue;
    observe_impostor_at(frame, box, d.box.center());
  }
}

void Redetector::observe_impostor_at(const cv::Mat& frame, const core::Box& box, core::Point2 at) {
  // A probe's dense response spans +-1.25 widths: near the target its peak
  // may be the target itself, which is no impostor.
  const auto off_target = [&](const Probe& p) {
    return std::abs(at.x_px + p.offset_px.x_px - box.center().x_px) > 0.5 * box.w_px ||
           std::abs(at.y_px + p.offset_px.y_px - box.center().y_px) > 0.25 * box.h_px;
  };
  const Probe ref = appearance_.probe_snapshot(Appearance::kReference, frame, at, box.h_px);
  if (off_target(ref)) impostor_level_ = std::max(impostor_level_, ref.peak);
  // The newest snapshot stands in for the memory frozen at a loss (a
  // freeze_lag or a presence hit older).
  if (memory_.snapshots() > 0) {
    const Probe mem = appearance_.probe_snapshot(memory_.newest_slot(), frame, at, box.h_px);
    if (off_target(mem)) {
      memory_bar_.window.add(tracked_.t_s, mem.peak);
      // Whether its clothes are the target's, looked at only when it could
      // raise that bar: the colour tier must beat it then.
      if (params_.rules.rule2_by_clothes && mem.peak > alike_bar_.window.max(tracked_.t_s)) {
        const core::Point2 peak_at{at.x_px + mem.offset_px.x_px, at.y_px + mem.offset_px.y_px};
        const core::Box there = core::Box::from_center(peak_at, box.w_px, box.h_px);
        if (!clothes_tell_apart(likeness_to_clothes(frame, there)))
          alike_bar_.window.add(tracked_.t_s, mem.peak);
      }
    }
  }
}

void Redetector::follow_motion(const core::Box& box) noexcept {
  const double dx = box.center().x_px - last_box_.center().x_px;
  velocity_x_px_ = 0.7 * velocity_x_px_ + 0.3 * dx;
  velocity_y_px_ = 0.7 * velocity_y_px_ + 0.3 * (box.center().y_px - last_box_.center().y_px);
  // Turning left (CCW) moves the scene right by the heading's shift.
  const double turn_px = motion_heading_px_ ? tracked_.heading_px - *motion_heading_px_ : 0.0;
  scene_velocity_x_px_ = 0.7 * scene_velocity_x_px_ + 0.3 * (dx - turn_px);
  motion_heading_px_ = tracked_.heading_px;
}

core::Side Redetector::side_at_last_hit(cv::Size frame_size) const noexcept {
  // Where the person was at the hit, moved by the robot's rotation since.
  const double x = last_hit_->box.center().x_px + (at_loss_.heading_px - last_hit_->heading_px);
  return side_of_motion(x, hit_scene_velocity_x_px_, frame_size);
}

bool Redetector::presence_changes_verdict(const cv::Mat& frame, const core::Box& box, double now_s,
                                          std::optional<EgoMotion> ego) {
  const PresenceVerdict p = presence_.update(frame, box, now_s, ego);
  people_checked_ = p.checked;
  if (p.person) {
    // The box is on the person now: what the memory holds so far, and the
    // loss detector's levels, are of the person.
    memory_.confirm();
    last_hit_ = tracked_;
    learn_walk();
    hit_scene_velocity_x_px_ = scene_velocity_x_px_;
    person_peak_level_ = loss_.peak_level();
    person_psr_level_ = loss_.psr_level();
    person_impostor_level_ = impostor_level_;
    memory_bar_.at_hit = memory_bar_.level;
    alike_bar_.at_hit = alike_bar_.level;
    person_context_ = context_;
  }
  // The detector has seen the person at another height for several checks:
  // the box's size, not the person, is wrong (scale re-anchor), and the
  // box is put where the detector found the person; it grows by at most
  // anchor_max_growth per anchor (PresenceCheck, LossParams).
  if (p.anchor) rescale_ = *p.anchor;
  return p.absent;
}

void Redetector::learn_walk() noexcept {
  hits_[hit_count_++ % hits_.size()] = tracked_;
  // The person's scene velocity from the oldest hit of the window to this
  // one: hits are the frames the people detector found the person on the
  // box, so unlike the box's own motion (which slides onto the background
  // during the misses before a no_person loss) both ends are the person.
  const Sighting& newest = tracked_;
  const Sighting* oldest = &newest;
  const std::size_t kept = std::min(hit_count_, hits_.size());
  for (std::size_t back = 1; back < kept; ++back) {
    const Sighting& h = hits_[(hit_count_ - 1 - back) % hits_.size()];
    if (newest.t_s - h.t_s > params_.rules.track_velocity_window_s) break;
    oldest = &h;
  }
  const double dt = newest.t_s - oldest->t_s;
  walk_velocity_px_s_ = dt > 0.0 ? (newest.scene_x() - oldest->scene_x()) / dt : 0.0;
  ground_walk_.reset();
  if (dt > 0.0 && newest.ground && oldest->ground)
    ground_walk_ = GroundPoint{(newest.ground->x_m - oldest->ground->x_m) / dt,
                               (newest.ground->y_m - oldest->ground->y_m) / dt};
}

void Redetector::follow_robot(cv::Size frame, double heading_px, std::optional<double> travel_m) noexcept {
  if (!travel_m || !depth_ || !(depth_->fx_px > 0.0)) return;
  // A differential drive moves along its heading.
  if (robot_travel_m_) {
    const double theta = heading_px / fx_for(frame);
    const double d = *travel_m - *robot_travel_m_;
    robot_.x_m += d * std::cos(theta);
    robot_.y_m += d * std::sin(theta);
  }
  robot_travel_m_ = travel_m;
}

double Redetector::fx_for(cv::Size frame) const noexcept {
  return depth_->fx_px * static_cast<double>(frame.width) / depth_->frame_width_px;
}

std::optional<double> Redetector::distance_of(const core::Box& box, cv::Size frame) const noexcept {
  if (!depth_ || !(box.h_px > 0.0) || frame.height <= 0) return std::nullopt;
  const double fy = depth_->fy_px * static_cast<double>(frame.height) / depth_->frame_height_px;
  return fy * depth_->person_height_m / box.h_px;
}

std::optional<GroundPoint> Redetector::ground_of(const core::Box& box, cv::Size frame, double heading_px,
                                                 GroundPoint robot) const noexcept {
  if (!depth_ || !(depth_->fx_px > 0.0) || !(box.h_px > 0.0) || frame.width <= 0 || frame.height <= 0)
    return std::nullopt;
  const double fx = fx_for(frame);
  // Pinhole: ahead at Z = fy x H / h, to the left by Z x (cx - u) / fx
  // (image x grows to the right, the heading counter-clockwise).
  const double ahead = *distance_of(box, frame);
  const double left = ahead * (0.5 * static_cast<double>(frame.width) - box.center().x_px) / fx;
  const double theta = heading_px / fx;
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return GroundPoint{robot.x_m + ahead * c - left * s, robot.y_m + ahead * s + left * c};
}

std::optional<double> Redetector::along_walk(const cv::Mat& frame, const Scored& s,
                                             double ego_px) const noexcept {
  if (!last_hit_ || !last_hit_->ground || !ground_walk_) return std::nullopt;
  // Re-acquired since her last hit: where she went from that place is not known.
  if (walk_stale_since_s_ && last_hit_->t_s <= *walk_stale_since_s_) return std::nullopt;
  const double speed = std::hypot(ground_walk_->x_m, ground_walk_->y_m);
  if (!(speed >= params_.rules.walk_min_speed_m_s) || !(speed > 0.0)) return std::nullopt;
  // Seen from where the robot stands now (moved by the travel search() was
  // given since the loss, none when not given), turned by the ego-motion since.
  const std::optional<GroundPoint> at =
      ground_of(candidate_box(s), frame.size(), at_loss_.heading_px + ego_px, robot_);
  if (!at) return std::nullopt;
  return ((at->x_m - last_hit_->ground->x_m) * ground_walk_->x_m +
          (at->y_m - last_hit_->ground->y_m) * ground_walk_->y_m) /
         speed;
}

std::optional<core::Box> Redetector::take_rescale() noexcept {
  std::optional<core::Box> r;
  if (!lost_) r = rescale_;
  rescale_.reset();
  return r;
}

void Redetector::rescaled(const core::Box& box) noexcept {
  // The next box is at the new size: no scale jump, and the side judged from it.
  loss_.rebase(box);
  last_box_ = box;
}

void Redetector::after_loss(LossCause cause, cv::Size frame_size) {
  at_loss_ = tracked_;
  require_person_ = cause == LossCause::kNoPerson;
  if (!require_person_) return;
  // The box was on the background for the whole miss run (seconds): the
  // snapshots and levels learnt since the last hit are the background's, and
  // the background still answers them (the long walk re-adopted it 46 times).
  if (memory_.freeze_confirmed()) memory_box_ = *memory_.frozen_box();
  if (person_peak_level_ > 0.0) {
    memory_peak_ = person_peak_level_;
    memory_psr_ = person_psr_level_;
  }
  // What the probes away from the box answered since then includes the
  // person, who was not on the box.
  impostor_level_ = person_impostor_level_;
  memory_bar_.level = memory_bar_.at_hit;
  alike_bar_.level = alike_bar_.at_hit;
  // So do the hard negatives: in the miss run they were ranked by their
  // likeness to the box's colours, the background's (the long walk at
  // 172.0-172.7 s: 8 of the 16 were patches beside the pillar the box was
  // on, 0.90-0.99 like it, 0.45 like the person), and they evict what was
  // learnt beside the person (a twin passing it); the patches beside a box
  // on background may also hold the person who walked out from under it.
  if (last_hit_) context_ = person_context_;
  if (last_hit_) side_ = side_at_last_hit(frame_size);
}

bool Redetector::person_confirms(const cv::Mat& frame, const core::Box& box) {
  if (!require_person_) return true;
  // After a no_person loss the memory may still answer the background it
  // was lost on; only the people detector tells them apart.
  const SearchRegion region{presence_.region(box, frame.size()), box.h_px};
  detector_.detect(frame, region, detections_);
  if (cost_model_ != nullptr) charged_ms_ += cost_model_->detect_ms(region);
  pass_.person_check = presence_.covers(box, detections_) ? 1 : 0;
  return pass_.person_check == 1;
}

void Redetector::declare_lost(cv::Size frame_size) {
  if (lost_) return;
  at_loss_ = tracked_;
  on_loss(frame_size);
}

void Redetector::on_loss(cv::Size frame_size) {
  lost_ = true;
  if (memory_.freeze()) memory_box_ = *memory_.frozen_box();
  side_ = side_of_motion(last_box_.center().x_px, velocity_x_px_, frame_size);
  memory_peak_ = loss_.peak_level();
  memory_psr_ = loss_.psr_level();
  // The loss detector learns its levels only after a warm-up: a loss inside
  // it takes the early levels (a fresh model answers above its steady level,
  // so they are if anything strict).
  if (memory_peak_ <= 0.0 && early_levels()) {
    memory_peak_ = early_peak_;
    memory_psr_ = early_psr_;
  }
  strips_.clear();
  next_strip_ = 0;
  strip_width_px_ = 0.0;
  probes_.clear();
  next_probe_ = 0;
  passes_ = 0;
  pending_.reset();
  confirmations_ = 0;
  seen_.clear();
  trail_.clear();
}

void Redetector::Cost::add(double v) noexcept {
  if (mean <= 0.0) {
    mean = v;
    return;
  }
  constexpr double kRate = 0.2;
  deviation += kRate * (std::abs(v - mean) - deviation);
  mean += kRate * (v - mean);
}

double Redetector::gate_radius_px(double h_px, double seconds_lost, double ego_px) const noexcept {
  const auto& r = params_.rules;
  return h_px * (r.gate_heights + r.gate_growth_heights_s * std::max(0.0, seconds_lost)) +
         r.gate_ego_gain * std::abs(ego_px);
}

Redetector::Gate Redetector::search_gate(double seconds_lost, double ego_px) const noexcept {
  const double h = memory_box_.h_px;
  if (require_person_ && last_hit_) {
    // The miss run lasted seconds (presence_misses x period at least) while
    // the box slid over background: the person was last seen at the hit, and
    // may have walked on, and the robot turned, since then, not since the loss.
    const double since_hit_s = seconds_lost + (at_loss_.t_s - last_hit_->t_s);
    const double ego_since_hit_px = ego_px + (at_loss_.heading_px - last_hit_->heading_px);
    const core::Point2 c = last_hit_->box.center();
    return {{c.x_px + ego_since_hit_px, c.y_px}, gate_radius_px(h, since_hit_s, ego_since_hit_px)};
  }
  const core::Point2 last = last_box_.center();
  return {{last.x_px + ego_px, last.y_px}, gate_radius_px(h, seconds_lost, ego_px)};
}

void Redetector::set_depth_model(const DepthModel& depth) {
  if (!(depth.fy_px > 0.0) || !(depth.frame_height_px > 0.0) || !(depth.person_height_m > 0.0))
    throw std::invalid_argument(
        "redetect: a depth model needs fy_px, frame_height_px and person_height_m > 0");
  const bool bearings = depth.fx_px > 0.0 && depth.frame_width_px > 0.0;
  if (!bearings && (depth.fx_px != 0.0 || depth.frame_width_px != 0.0))
    throw std::invalid_argument(
        "redetect: a depth model's fx_px and frame_width_px must both be > 0 (bearings) or both 0");
  depth_ = depth;
}

double Redetector::search_size_ratio(double seconds_lost, int frame_rows) const noexcept {
  const auto& r = params_.rules;
  const double narrow = r.max_size_ratio;
  if (!depth_ || !(r.search_walk_speed_m_s > 0.0) || frame_rows <= 0) return narrow;
  // The person was last seen where the box was at the loss; after a
  // no_person loss at the last presence hit (the box slid over background
  // for seconds since, the person walked on).
  const bool at_hit = require_person_ && last_hit_;
  const double seen_h = at_hit ? last_hit_->box.h_px : last_box_.h_px;
  if (!(seen_h > 0.0)) return narrow;
  const double since_s = std::max(0.0, seconds_lost + (at_hit ? at_loss_.t_s - last_hit_->t_s : 0.0));
  const double fy = depth_->fy_px * static_cast<double>(frame_rows) / depth_->frame_height_px;
  const double distance_m = fy * depth_->person_height_m / seen_h;
  const double walked = (distance_m + r.search_walk_speed_m_s * since_s) / distance_m;
  return std::clamp(walked, narrow, std::max(narrow, r.search_max_size_ratio));
}

std::optional<Redetector::Gate> Redetector::walk_gate(double seconds_lost, double ego_px) const noexcept {
  if (!require_person_ || !last_hit_) return std::nullopt;
  const auto& r = params_.rules;
  // search_gate() is centred on the place at the last hit, moved by the
  // robot's rotation since that hit; the person went on walking.
  const Gate from_hit = search_gate(seconds_lost, ego_px);
  const double since_hit_s = std::max(0.0, seconds_lost + (at_loss_.t_s - last_hit_->t_s));
  const double walked_px = walk_velocity_px_s_ * since_hit_s;
  const double half_width =
      memory_box_.h_px * (r.track_gate_heights + r.track_gate_growth_heights_s * since_hit_s) +
      r.track_gate_speed_share * std::abs(walked_px);
  return Gate{{from_hit.center.x_px + walked_px, from_hit.center.y_px}, half_width};
}

void Redetector::plan_strips(cv::Size frame, core::Point2 gate_center, double radius, double h_px) {
  strips_.clear();
  next_strip_ = 0;
  const cv::Rect image(0, 0, frame.width, frame.height);
  const double half_w = radius + 0.5 * h_px;  // a person centred on the rim is still whole
  const GateHeight v = gate_height_px(radius);
  const cv::Rect gate = cv::Rect(cv::Point(static_cast<int>(gate_center.x_px - half_w),
                                           static_cast<int>(gate_center.y_px - v.above)),
                                 cv::Point(static_cast<int>(gate_center.x_px + half_w),
                                           static_cast<int>(gate_center.y_px + v.below))) &
                        image;
  if (gate.empty()) return;
  // Until the detector's cost is known, a strip of a few persons' width.
  if (strip_width_px_ <= 0.0) {
    strip_width_px_ = detector_ms_per_work_.mean > 0.0 ? gate.width : std::min(gate.width * 1.0, 3.0 * h_px);
  }
  // Neighbouring strips overlap by a person's width so nobody is cut in two.
  const int overlap = static_cast<int>(0.5 * h_px);
  const int width = std::max(static_cast<int>(strip_width_px_), overlap + 1);
  for (int x = gate.x; x < gate.x + gate.width; x += width - overlap) {
    strips_.emplace_back(x, gate.y, std::min(width, gate.x + gate.width - x), gate.height);
    if (x + width >= gate.x + gate.width) break;
  }
  if (side_ == core::Side::kRight) std::reverse(strips_.begin(), strips_.end());
}

void Redetector::plan_probes(cv::Size frame, core::Point2 gate_center, double radius) {
  probes_.clear();
  next_probe_ = 0;
  const double step = std::max(2.0, params_.rules.probe_step_widths * memory_box_.w_px);
  // The row spans the gate, clipped to the image (a centre outside cannot be
  // a whole target); each probe covers +-step/2 around it.
  const double lo = std::max(gate_center.x_px - radius, 0.0);
  const double hi = std::min(gate_center.x_px + radius, static_cast<double>(frame.width));
  if (hi < lo) return;
  const double c = std::clamp(gate_center.x_px, lo, hi);
  plan_probe_rows(frame, gate_center.y_px);
  for (const double y : probe_rows_) {
    probes_.push_back({c, y});
    for (double d = step; c - d >= lo - 0.5 * step || c + d <= hi + 0.5 * step; d += step) {
      // Outward, the loss side first at each distance.
      const double first = side_ == core::Side::kRight ? c + d : c - d;
      const double second = side_ == core::Side::kRight ? c - d : c + d;
      for (double x : {first, second}) {
        if (x >= lo - 0.5 * step && x <= hi + 0.5 * step) probes_.push_back({std::clamp(x, lo, hi), y});
      }
    }
  }
}

void Redetector::plan_probe_rows(cv::Size frame, double center_y) {
  // The row at the last height covers the flat gate (a probe's response
  // spans the window, 2.5 target heights); a target seen moving up or down
  // gets rows over its vertical motion too, the way it was going.
  probe_rows_.assign(1, center_y);
  const double step = std::max(2.0, params_.rules.probe_step_widths * memory_box_.h_px);
  const double reach = vertical_motion_px(passes_);
  const double toward = velocity_y_px_ < 0.0 ? -1.0 : 1.0;
  for (double d = step; d <= reach + 0.5 * step; d += step) {
    const double y = center_y + toward * d;
    if (y < 0.0 || y > static_cast<double>(frame.height)) break;
    probe_rows_.push_back(y);
  }
}

double Redetector::vertical_motion_px(std::int64_t passes) const noexcept {
  const auto& r = params_.rules;
  const double speed = std::max(0.0, std::abs(velocity_y_px_) - r.gate_motion_floor * memory_box_.h_px);
  return r.gate_motion_gain * speed * static_cast<double>(std::max<std::int64_t>(0, passes));
}

Redetector::GateHeight Redetector::gate_height_px(double radius) const noexcept {
  // People walk on the ground: the gate is flatter than it is wide. A target
  // seen moving up (or down) may have gone on that way, not the other.
  const double flat = 0.75 * memory_box_.h_px + 0.25 * radius;
  const double motion = vertical_motion_px(passes_);
  return velocity_y_px_ < 0.0 ? GateHeight{flat + motion, flat} : GateHeight{flat, flat + motion};
}

Redetector::Scored Redetector::probe_once(const cv::Mat& frame, core::Point2 c, double h_px) const {
  const Probe p = appearance_.probe(frame, c, h_px);
  return {{c.x_px + p.offset_px.x_px, c.y_px + p.offset_px.y_px}, p.peak, p.psr, h_px};
}

core::Box Redetector::candidate_box(const Scored& s) const noexcept {
  const double h = s.h_px > 0.0 ? s.h_px : memory_box_.h_px;
  return core::Box::from_center(s.center, memory_box_.w_px * h / memory_box_.h_px, h);
}

Redetector::Scored Redetector::relocate(const cv::Mat& frame, const Scored& first) const {
  // Eq. 26-27: the peak of the dense response over the (larger than the box)
  // sampling window is the value at the peak's offset, so a probe's centre
  // plus offset and its peak belong together; probing again there centres
  // the sample (the cosine window no longer damps it) and refines the offset.
  Scored s = first;
  for (std::int64_t i = 1; i < params_.rules.relocate_iterations; ++i)
    s = probe_once(frame, s.center, s.h_px);
  return s;
}

bool Redetector::in_gate(core::Point2 c, core::Point2 predicted, double radius) const noexcept {
  const GateHeight v = gate_height_px(radius);
  const double dy = c.y_px - predicted.y_px;
  return std::abs(c.x_px - predicted.x_px) <= radius + 0.5 * memory_box_.w_px && dy <= v.below &&
         -dy <= v.above;
}

void Redetector::learn_early_levels(const track::TrackResult& r, bool confident) noexcept {
  if (!confident) return;
  ++early_frames_;
  const double rate = 1.0 / static_cast<double>(early_frames_);
  early_peak_ += rate * (r.peak - early_peak_);
  early_psr_ += rate * (r.psr - early_psr_);
}

bool Redetector::early_levels() const noexcept {
  // A mean needs two frames.
  return params_.rules.early_levels && early_frames_ >= 2 && start_colour_level_ > 0.0;
}

double Redetector::reference_peak_level() const noexcept {
  const double learnt = memory_.reference_peak_level();
  return learnt > 0.0 || !early_levels() ? learnt : early_peak_;
}

double Redetector::reference_psr_level() const noexcept {
  const double learnt = memory_.reference_psr_level();
  return learnt > 0.0 || !early_levels() ? learnt : early_psr_;
}

double Redetector::colour_level() const noexcept {
  const double learnt = memory_.colour_level();
  return learnt > 0.0 || !early_levels() ? learnt : start_colour_level_;
}

bool Redetector::levels_learnt() const noexcept {
  // The memory's own levels need two snapshots; before that (a loss right
  // after the start) the early levels stand in when on: how the target
  // answered the first frames' model, which is the one snapshot the memory
  // holds then (the reference), and how alike to its start colours it stayed.
  const auto& rules = params_.rules;
  return (!rules.check_reference || reference_peak_level() > 0.0) &&
         (rules.colour_relative <= 0.0 || colour_level() > 0.0);
}

namespace {
/// The level rule 3 is relative to: the tracker's, or the aged memory's when
/// known and lower (a memory a ring's span old answering the tracked target).
double level_for_rule3(bool aged_levels, double tracker_level, double aged_level) noexcept {
  return aged_levels && aged_level > 0.0 ? std::min(tracker_level, aged_level) : tracker_level;
}
}  // namespace

double Redetector::peak_level() const noexcept {
  return level_for_rule3(params_.rules.aged_levels, memory_peak_, memory_.aged_peak_level());
}

double Redetector::psr_level() const noexcept {
  return level_for_rule3(params_.rules.aged_levels, memory_psr_, memory_.aged_psr_level());
}

double Redetector::peak_threshold() const noexcept {
  const auto& r = params_.rules;
  return std::max(r.accept_threshold, r.accept_relative * peak_level());
}

double Redetector::psr_threshold() const noexcept { return params_.rules.accept_relative * psr_level(); }

bool Redetector::rule3(const cv::Mat& frame, const Scored& s, double seconds_lost, double ego_px,
                       Assessment& a) const {
  const auto& rules = params_.rules;
  // Without learnt levels (lost right after the start) nothing can be
  // verified as the target, and the target is unique: keep searching.
  if (!levels_learnt()) return false;
  const double h = candidate_box(s).h_px;
  // Rule 3 again under the reference (the target as it was chosen): a
  // look-alike of the recent appearance that is not the person chosen fails.
  const bool reference = rules.check_reference && reference_peak_level() > 0.0;
  if (reference) {
    const Probe ref = appearance_.probe_snapshot(Appearance::kReference, frame, s.center, h);
    a.reference_peak = ref.peak;
    a.reference_psr = ref.psr;
  }
  // Rule 3 in colour: the filter answers to shape and pose, the colour
  // signature to the clothes; a look-alike in other clothes fails here.
  const double level = colour_level();
  const bool tier = rules.colour_tier_relative > 0.0 && level > 0.0;
  if ((rules.colour_relative > 0.0 || tier) && level > 0.0) {
    const auto colour = ColourSignature::of(frame, candidate_box(s));
    a.colour = colour.similarity(memory_.frozen_colour());
    if (colour.valid() && memory_.frozen_colour().valid()) a.likeness = a.colour;
    a.start_colour = colour.similarity(start_colour_);
    a.context = context_.closest(colour);
  }
  // The peaks at `rel` x their levels; the PSRs too, or (psr_floor) at the
  // loss detector's weak-frame floor: the PSR of a target found again after
  // a while falls further below the tracked level than its peak (about 0.48
  // of it against 0.65 in followd-eval --long-term), a sharp peak is not what
  // identifies it. The reference's PSR is always held to the floor only:
  // relative to its level it tells the target from others the wrong way
  // round (followd-eval --long-term, in the gate: returning targets median
  // 0.70 of the level, 28 % at 0.85; the best other candidates 0.94, 70 %),
  // so at 0.85 x level it refused mainly returning targets (Basketball 504).
  const auto response_holds = [&](double rel, bool psr_floor) {
    const double min_psr = params_.loss.min_psr;
    return s.peak >= std::max(rules.accept_threshold, rel * peak_level()) &&
           s.psr >= (psr_floor ? min_psr : rel * psr_level()) &&
           (!reference || (a.reference_peak >= rel * reference_peak_level() && a.reference_psr >= min_psr));
  };
  // Rule 2 over what was in view while the target was tracked (the target
  // is unique): the memory must answer the candidate above anything else it
  // answered then (observe_impostors, by rule 2's margin). Where the memory
  // answers others as high as the target (Bolt's runners in the next lanes:
  // 0.45-0.49 against his own 0.38) nothing can be told apart: keep searching.
  // (rules.rule2_by_clothes: the colour tier, whose colours are the
  // target's, only against what was in its clothes.)
  const auto beats = [&](double bar) { return bar <= 0.0 || s.peak >= rules.unique_ratio * bar; };
  const bool beats_in_view = beats(memory_bar_.level);
  if (!beats_in_view && !(rules.rule2_by_clothes && beats(alike_bar_.level))) return false;
  const bool strict =
      beats_in_view && response_holds(rules.accept_relative, false) &&
      (rules.colour_relative <= 0.0 || level <= 0.0 || a.colour >= rules.colour_relative * level);
  // The colour tier: the clothes vouch for a candidate the (pose-sensitive)
  // memory answers weakly, if they are the target's, now and as chosen at
  // the start (a memory drifted onto someone else has his colours), and
  // nearer the target than anything seen in view while tracking (the hard
  // negatives) by more than the target's own variation between snapshots
  // (1 - colour level): a smaller difference is noise, a twin in the same
  // clothes is not told apart.
  // After a no_person loss only in the walk's gate: the memory is then the
  // last presence hit's, seconds old, and the rule-1 gate grown by those
  // seconds, wide; a twin in the target's clothes elsewhere in it passes on
  // colour (the human long walk followed one for 90 s). What tells the
  // target from a twin is not how it looks but where its own walk leads
  // (pillar: the person back 4.4 s after the last hit, 47 px from where the
  // walk at the hits, 39 px/s, led, 218 px from the hit's place; the walk's
  // gate +-349 px there, the rule-1 gate over 2000 px).
  const std::optional<Gate> walk = walk_gate(seconds_lost, ego_px);
  a.on_walk = walk && std::abs(s.center.x_px - walk->center.x_px) <= walk->radius_px;
  // Whatever the loss, on the ground: a candidate behind the place the
  // target was last seen, against the way she was walking, is not vouched
  // for by the clothes or the reference alone (the long walk's twin, in her
  // clothes, walking the other way while she was hidden behind the kiosk:
  // adopted on the impostor tier 19.5 s after the loss with the rule-1 gate
  // over the whole view). The strict rule 3 is not limited by it.
  a.walk_along_m = along_walk(frame, s, ego_px);
  const double back_margin_m =
      rules.walk_back_m + rules.walk_back_share * distance_of(candidate_box(s), frame.size()).value_or(0.0);
  a.against_walk = rules.walk_back_m > 0.0 && a.walk_along_m && *a.walk_along_m < -back_margin_m;
  const double start_level = start_colour_level_;
  a.clothes_vouch = !a.against_walk && (!require_person_ || a.on_walk) && tier && start_level > 0.0 &&
                    a.colour >= rules.colour_tier_colour * level &&
                    a.start_colour >= rules.colour_tier_colour * start_level &&
                    a.colour > a.context + (1.0 - level);
  a.colour_tier = !strict && a.clothes_vouch && response_holds(rules.colour_tier_relative, true);
  // The impostor tier: where the clothes do not tell the target from its
  // surroundings, the reference may: a candidate it answers above anything
  // else it answered in view while the target was tracked (by rule 2's
  // margin), with the target's colours at the strict bar.
  // (Not after a no_person loss either, as the colour tier.)
  a.by_clothes = a.colour_tier && !beats_in_view;
  a.impostor_tier =
      beats_in_view && !require_person_ && !a.against_walk && !strict && !a.colour_tier && reference &&
      impostor_level_ > 0.0 && start_level > 0.0 && response_holds(rules.colour_tier_relative, true) &&
      a.reference_peak >= rules.unique_ratio * impostor_level_ && a.colour >= rules.colour_relative * level &&
      a.start_colour >= rules.colour_relative * start_level;
  return strict || a.colour_tier || a.impostor_tier;
}

const ColourSignature& Redetector::target_clothes(const cv::Mat& frame) {
  if (lost_) return memory_.frozen_colour();
  if (!tracked_colour_) tracked_colour_ = ColourSignature::of(frame, tracked_.box);
  return *tracked_colour_;
}

std::optional<double> Redetector::likeness_to_clothes(const cv::Mat& frame, const core::Box& box) {
  const ColourSignature rival = ColourSignature::of(frame, box);
  const ColourSignature& target = target_clothes(frame);
  if (!rival.valid() || !target.valid()) return std::nullopt;
  return rival.similarity(target);
}

bool Redetector::clothes_tell_apart(std::optional<double> likeness) const noexcept {
  const auto& rules = params_.rules;
  const double level = colour_level();
  return likeness && rules.colour_tier_relative > 0.0 && level > 0.0 &&
         *likeness < rules.colour_tier_colour * level;
}

double Redetector::pass_elapsed_ms() const noexcept {
  return cost_model_ != nullptr
             ? charged_ms_
             : std::chrono::duration<double, std::milli>(clock_.now() - pass_start_).count();
}

void Redetector::charge_probes(double n) noexcept {
  if (cost_model_ != nullptr) charged_ms_ += n * cost_model_->probe_ms();
}

bool Redetector::judge_rule3(const cv::Mat& frame, const Scored& c, const PassContext& pass, Assessment& a) {
  a = {};
  const bool r3 = rule3(frame, c, pass.seconds_lost, pass.ego_px, a);
  charge_probes(pass.reference_probes);
  return r3;
}

double Redetector::elsewhere_than(const Scored& c, const PassContext& pass, bool own_trail,
                                  bool by_clothes) const noexcept {
  const double c_scene_x = c.center.x_px - pass.ego_px;
  double highest = 0.0;
  for (const auto& e : seen_) {
    if ((own_trail && on_trail(e)) || (by_clothes && e.other_clothes)) continue;
    const double walked =
        params_.rules.unique_speed_heights_s * pass.h * std::max(0.0, pass.seconds_lost - e.seconds);
    const double rode = vertical_motion_px(passes_ - e.pass);
    if (std::abs(e.scene_x - c_scene_x) > memory_box_.w_px + walked ||
        std::abs(e.y - c.center.y_px) > 0.5 * pass.h + walked + rode) {
      highest = std::max(highest, e.peak);
    }
  }
  return highest;
}

void Redetector::mark_other_clothes(const Scored& c, const PassContext& pass) noexcept {
  const double scene_x = c.center.x_px - pass.ego_px;
  for (auto& e : seen_) {
    if (e.pass == passes_ && std::abs(e.scene_x - scene_x) <= memory_box_.w_px &&
        std::abs(e.y - c.center.y_px) <= 0.5 * pass.h)
      e.other_clothes = true;
  }
}

void Redetector::report_best(const Scored& s, const PassContext& pass) noexcept {
  pass_.best_peak = s.peak;
  pass_.best_center = s.center;
  pass_.best_psr = s.psr;
  pass_.best_in_gate = in_gate(s.center, pass.predicted, pass.radius);
}

Redetector::Rule2Verdict Redetector::judge_on_rule2(const cv::Mat& frame, const Scored& best,
                                                    const PassContext& pass) {
  const auto& rules = params_.rules;
  Rule2Verdict v{best};
  if (!levels_learnt()) return v;
  bool best_r3 = false;
  if (in_gate(best.center, pass.predicted, pass.radius) && best.peak >= pass.weakest_peak) {
    // Rule 2 over the passes: against everything elsewhere, or on the colour
    // tier only against what was not told apart by its clothes.
    const bool unique = best.peak >= rules.unique_ratio * pass.runner_up;
    v.judged = unique || rules.rule2_by_clothes;
    best_r3 = v.judged && judge_rule3(frame, best, pass, v.a);
    v.by_clothes = !unique || v.a.by_clothes;
    // By the clothes whenever they vouch for it: strict rule 3 (the memory
    // answers it as the tracked target) is no weaker evidence than the tier
    // (Basketball f331 of a retrained memory: strict on the passes its
    // reference answered 0.231 x its level, refused then for a rival the
    // tier's passes in between were judged without).
    v.accepted =
        best_r3 &&
        (unique || (v.a.clothes_vouch &&
                    best.peak >= rules.unique_ratio * elsewhere_than(best, pass, pass.on_own_trail, true)));
  }
  if (!v.accepted && rules.rule2_by_clothes) judge_beside_rival(frame, best, best_r3, pass, v);
  return v;
}

void Redetector::judge_beside_rival(const cv::Mat& frame, const Scored& best, bool best_r3,
                                    const PassContext& pass, Rule2Verdict& v) {
  // Rivals in other clothes than the target (PETS09: a walker beside it
  // that the memory answers above the target).
  const auto& rules = params_.rules;
  // Rule 3 compared the best's colours when it judged it (v.judged), with the
  // frozen snapshot, which target_clothes() is while lost.
  const bool best_other =
      clothes_tell_apart(v.judged ? v.a.likeness : likeness_to_clothes(frame, candidate_box(best)));
  if (best_other) mark_other_clothes(best, pass);
  const bool best_on_tier = best_r3 && v.a.clothes_vouch;
  if (!best_other && !best_on_tier) return;
  const auto far_from_best = [&](const Scored& c) {
    return std::abs(c.center.x_px - best.center.x_px) > memory_box_.w_px;
  };
  const Scored* other = nullptr;
  for (const auto& c : scored_) {
    if (far_from_best(c) && (other == nullptr || c.peak > other->peak)) other = &c;
  }
  if (other == nullptr ||
      pass_elapsed_ms() + (pass.relocation_probes + pass.reference_probes) * probe_ms_.bound() >
          pass.budget_ms)
    return;
  const Scored alt = relocate(frame, *other);
  charge_probes(pass.relocation_probes);
  const bool alt_far = far_from_best(alt);
  const bool alt_other = alt_far && clothes_tell_apart(likeness_to_clothes(frame, candidate_box(alt)));
  if (alt_other) mark_other_clothes(alt, pass);
  if (!best_other && alt_other) {
    // The best is on the colour tier, the runner-up in other clothes.
    v.accepted = best.peak >= rules.unique_ratio * elsewhere_than(best, pass, pass.on_own_trail, true);
    v.by_clothes = true;
    return;
  }
  // The best in other clothes: the other one on the colour tier.
  if (!best_other || alt_other) return;
  Assessment alt_a;
  if (alt_far && in_gate(alt.center, pass.predicted, pass.radius) && alt.peak >= pass.weakest_peak &&
      judge_rule3(frame, alt, pass, alt_a) && alt_a.clothes_vouch &&
      alt.peak >= rules.unique_ratio * elsewhere_than(alt, pass, continues_trail(alt, pass), true))
    v = {alt, alt_a, v.judged, true, true, true};
}

bool Redetector::continues_trail(const Scored& c, const PassContext& pass) const noexcept {
  return params_.rules.unique_own_trail && !trail_.empty() && trail_.back().pass == passes_ - 1 &&
         std::hypot(trail_.back().scene_x - (c.center.x_px - pass.ego_px), trail_.back().y - c.center.y_px) <=
             params_.rules.confirm_px * pass.h;
}

bool Redetector::on_trail(const Seen& e) const noexcept {
  // The same nearness as rule 2's within one pass: a target width across,
  // half a height up or down.
  return std::any_of(trail_.begin(), trail_.end(), [&](const TrailPoint& p) {
    return p.pass == e.pass && std::abs(e.scene_x - p.scene_x) <= memory_box_.w_px &&
           std::abs(e.y - p.y) <= 0.5 * memory_box_.h_px;
  });
}

Assessment Redetector::assess(const cv::Mat& frame, core::Point2 c, double seconds_lost,
                              double ego_px) const {
  Assessment a;
  if (!lost_ || frame.empty()) return a;
  const double h = memory_box_.h_px;
  const Gate gate = search_gate(seconds_lost, ego_px);
  const Scored s = relocate(frame, probe_once(frame, c, h));
  a.peak = s.peak;
  a.psr = s.psr;
  a.center = s.center;
  a.in_gate = in_gate(s.center, gate.center, gate.radius_px);
  a.rule3 = rule3(frame, s, seconds_lost, ego_px, a);
  return a;
}

std::optional<core::Box> Redetector::search(const cv::Mat& frame, double seconds_lost, double ego_px,
                                            std::optional<double> travel_m) {
  pass_start_ = clock_.now();
  charged_ms_ = 0.0;
  pass_ = {};
  pass_.detections = -1;
  if (!lost_ || frame.empty()) return std::nullopt;
  // The search may drive (servo.trail_speed_m_s): the robot's place follows
  // it, or every candidate would read as far behind her last place as it drove.
  follow_robot(frame.size(), at_loss_.heading_px + ego_px, travel_m);
  const double h = memory_box_.h_px;
  const Gate gate = search_gate(seconds_lost, ego_px);
  const core::Point2 predicted = gate.center;
  const double radius = gate.radius_px;
  const double budget = params_.detector.budget_ms;
  // Who walked away (or nearer) while out of view is another size.
  const double size_ratio = search_size_ratio(seconds_lost, frame.rows);
  pass_.size_ratio = size_ratio;

  // The budget is a bound on the whole pass: the probes that finish it (the
  // re-location of the two strongest, eq. 26-27, and the reference check)
  // are reserved up front, the detector and the probe row only get what is
  // left, each judged on its own running cost before it starts.
  const auto& rules = params_.rules;
  const double relocation_probes = static_cast<double>(rules.relocate_iterations - 1);
  const double finishing_probes = relocation_probes + (rules.check_reference ? 1.0 : 0.0);
  const auto fits = [&](double ms) {
    return pass_elapsed_ms() + ms + finishing_probes * probe_ms_.bound() <= budget;
  };
  const auto timed_probe = [&](core::Point2 c, double h_px) {
    const double before = pass_elapsed_ms();
    scored_.push_back(probe_once(frame, c, h_px));
    charge_probes(1.0);
    const double ms = pass_elapsed_ms() - before;
    probe_ms_.add(ms);
  };

  // Candidates: the one awaiting confirmation first, then the people
  // detector's boxes of a plausible size (on its passes), then the probe row
  // (at the last height: the robot turns, the scene moves sideways).
  scored_.clear();
  if (pending_) timed_probe(pending_->center, pending_->h_px);
  const bool detector_pass = passes_++ % std::max<std::int64_t>(1, params_.detector.every_passes) == 0;
  if (detector_pass) {
    if (next_strip_ >= strips_.size()) plan_strips(frame.size(), predicted, radius, h);
    detections_.clear();
    if (next_strip_ < strips_.size()) {
      const cv::Rect strip = strips_[next_strip_];
      const SearchRegion region{strip, h, size_ratio};
      // The time is learnt per unit of the detector's work, not per strip
      // pixel: HOG resizes the strip so that the smallest person looked for
      // fills its window, so a pixel costs about (size_ratio / h)^2. Learnt
      // per pixel, the long walk's last searches that ran it (a 104 px
      // person, 313-315 s: 2.6e-4 ms a pixel) priced the strip of a near
      // person (lap 2's pillar with the trail drive, 414 px: 1.7e-5 to
      // 6e-5 ms a pixel) at 99.5 ms against the 30 ms budget; a strip is
      // never narrower than 1.5 heights and the estimate changes only when
      // the detector runs: it never ran in that search (0 of 241 passes, she
      // in view for 4 s) and the search timed out.
      const double work = detector_.work(region);
      const double expected = detector_ms_per_work_.bound() * work;
      pass_.strip_expected_ms = expected;
      if (fits(expected)) {
        ++next_strip_;
        pass_.strip = strip;
        const double before = pass_elapsed_ms();
        detector_.detect(frame, region, detections_);
        if (cost_model_ != nullptr) charged_ms_ += cost_model_->detect_ms(region);
        const double ms = pass_elapsed_ms() - before;
        detector_ms_per_work_.add(ms / std::max(1.0, work));
        pass_.detections = static_cast<int>(detections_.size());
      } else if (cost_model_ == nullptr) {
        // On the wall clock the estimate may be a load spike's: a strip never
        // narrower than 1.5 heights would then keep the detector off for the
        // whole search (the presence check lowers its own estimate the same
        // way). Lowered on each skip, it is tried again and measured.
        detector_ms_per_work_.mean *= kSkippedCallDecay;
        detector_ms_per_work_.deviation *= kSkippedCallDecay;
      }
      // Keep the detector's share near half the budget: narrower strips
      // when too slow (or when it did not fit at all), wider when there is room.
      const double ms = detector_ms_per_work_.bound() * work;
      if (ms > 0.5 * budget && strip_width_px_ > 1.5 * h) {
        strip_width_px_ = std::max(1.5 * h, strip_width_px_ * 0.4 * budget / ms);
        next_strip_ = strips_.size();  // re-plan the round at the new width
      } else if (ms < 0.25 * budget) {
        // Never wider than the frame: unbounded growth on fast passes overflowed
        // the int conversion in plan_strips (found by the guider's closed-loop test).
        strip_width_px_ = std::min(strip_width_px_ * 1.25, static_cast<double>(frame.cols));
      }
    }
    for (const auto& d : detections_) {
      const double r = d.box.h_px / h;
      if (r > size_ratio || r < 1.0 / size_ratio) continue;
      if (!fits(probe_ms_.bound())) break;
      timed_probe(d.box.center(), h);
      // A person of another size than the memory's (walked nearer or away
      // while out of view) answers the memory weakly on a sample scaled for
      // the memory's height: the sample scaled for the detection's height
      // makes the person fill the memory's template again (the window is
      // the memorised one, resized). The higher answer is the candidate.
      if ((r > rules.rescale_probe_ratio || r < 1.0 / rules.rescale_probe_ratio) && fits(probe_ms_.bound()))
        timed_probe(d.box.center(), d.box.h_px);
    }
  }
  // The probe row: as many probes as the rest of the budget holds (one at
  // least, so the search always advances, even on a machine too slow for the
  // budget, and a pending candidate is never confirmed without looking
  // elsewhere); the next pass continues the row.
  if (next_probe_ >= probes_.size()) plan_probes(frame.size(), predicted, radius);
  for (bool first = true; next_probe_ < probes_.size() && (first || fits(probe_ms_.bound())); first = false) {
    timed_probe(probes_[next_probe_++], h);
    ++row_probes_;
  }
  pass_.candidates = static_cast<int>(scored_.size());

  // Rule 2 on the re-located responses (eq. 26-27): the two strongest raw
  // responses are refined (the second when the budget holds it), the best of
  // them is the candidate j*.
  const auto stronger = [](const Scored& a, const Scored& b) { return a.peak > b.peak; };
  const std::size_t refine = std::min<std::size_t>(2, scored_.size());
  std::partial_sort(scored_.begin(), scored_.begin() + static_cast<std::ptrdiff_t>(refine), scored_.end(),
                    stronger);
  Scored best{};
  for (std::size_t i = 0; i < refine; ++i) {
    if (i > 0 && !fits(0.0)) break;  // the reserve covers exactly this one and the reference check
    const Scored s = relocate(frame, scored_[i]);
    charge_probes(relocation_probes);
    if (i == 0 || s.peak > best.peak) best = s;
  }
  if (refine == 0) best.center = predicted;
  // The target is unique (rule 2 over all candidates, not only this pass's):
  // the best must stand out from every response found elsewhere in the
  // recent passes, which together sweep the gate (another person or a
  // look-alike background). An older response counts only beyond the
  // distance a person can have walked since (it may be the best itself),
  // and, vertically, beyond what the target's own vertical motion before
  // the loss carries it in as many passes (the gate's, vertical_motion_px:
  // the Surfer rides 0.5 heights a frame, and its own place two passes
  // before counted as elsewhere and refused it). Not horizontally: the
  // image's horizontal velocity at a loss is mostly the camera's (the robot
  // turning, a pan), the gate's ego term covers that.
  const double window_s = params_.rules.unique_window_s;
  std::erase_if(seen_, [&](const Seen& e) { return seconds_lost - e.seconds > window_s; });
  for (const auto& s : scored_) {
    if (seen_.size() == kSeenCapacity) seen_.erase(seen_.begin());
    seen_.push_back({s.center.x_px - ego_px, s.center.y_px, s.peak, seconds_lost, passes_});
  }
  // The best's own trail is not elsewhere: the best of each pass, followed
  // pass to pass while it moves at most confirm_px heights (in scene
  // coordinates) from the one before, is one object however fast it moves
  // in the image (the camera turning with no ego-motion known). A jump
  // starts a new trail; every response off the trail still counts.
  PassContext pass{seconds_lost, ego_px, predicted, radius, h};
  pass.on_own_trail = refine > 0 && continues_trail(best, pass);
  pass.runner_up = elsewhere_than(best, pass, pass.on_own_trail, false);
  pass_.runner_up = pass.runner_up;

  // Rule 1 (eq. 23) and rule 3 (eq. 25) must hold for it.
  report_best(best, pass);
  pass_.threshold = peak_threshold();
  pass_.psr_threshold = psr_threshold();
  const double weakest = rules.colour_tier_relative > 0.0
                             ? std::min(rules.accept_relative, rules.colour_tier_relative)
                             : rules.accept_relative;
  pass.weakest_peak = std::max(rules.accept_threshold, weakest * peak_level());
  pass.reference_probes = rules.check_reference && reference_peak_level() > 0.0 ? 1.0 : 0.0;
  pass.relocation_probes = relocation_probes;
  pass.budget_ms = budget;
  const Rule2Verdict v = refine > 0 ? judge_on_rule2(frame, best, pass) : Rule2Verdict{best};
  // The trail goes on with the pass's candidate: the alternative when it
  // was accepted beside a rival in other clothes (its trail is the one the
  // next pass's candidate continues), else the best.
  if (refine == 0) {
    trail_.clear();
  } else {
    const Scored& on = v.alternative && v.accepted ? v.candidate : best;
    if (!continues_trail(on, pass)) trail_.clear();
    if (trail_.size() == kSeenCapacity) trail_.erase(trail_.begin());
    trail_.push_back({on.center.x_px - ego_px, on.center.y_px, passes_});
  }
  best = v.candidate;
  if (v.alternative) report_best(best, pass);
  pass_.accepted = v.accepted;
  pass_.alternative = v.alternative;
  if (v.judged || v.accepted) {
    pass_.by_clothes = v.accepted && v.by_clothes;
    pass_.reference_peak = v.a.reference_peak;
    pass_.colour = v.a.colour;
    pass_.context = v.a.context;
    pass_.colour_tier = v.a.colour_tier;
    pass_.impostor_tier = v.a.impostor_tier;
    pass_.on_walk = v.a.on_walk;
    pass_.against_walk = v.a.against_walk;
    pass_.walk_along_m = v.a.walk_along_m.value_or(0.0);
    pass_.colour_level = colour_level();
  }
  std::optional<core::Box> found;
  if (pass_.accepted) {
    if (pending_ && distance_px(pending_->center, best.center) <= params_.rules.confirm_px * h) {
      ++confirmations_;
    } else {
      confirmations_ = 1;
      // Rule 2 is over every candidate of the gate: before it is confirmed,
      // the probe row must have swept the whole gate once more.
      pending_since_probe_ = row_probes_;
      pending_row_ = probes_.size();
      pending_sights_.clear();
    }
    pending_ = best;
    sight_pending(frame, best, seconds_lost, ego_px);
    const bool gate_swept = row_probes_ - pending_since_probe_ >= pending_row_;
    // The tiers that the clothes or the reference vouch for cannot tell her
    // from a twin in her clothes; where the twin goes can: over the
    // confirming passes her walk must be the candidate's (walk_confirm_s).
    const bool motion_weak = pass_.colour_tier || pass_.impostor_tier;
    const MotionVerdict motion = motion_weak ? judge_motion(seconds_lost) : MotionVerdict{};
    pass_.motion_span_s = motion.span_s;
    pass_.motion_velocity = motion.velocity;
    pass_.motion_along_m_s = motion.along_m_s;
    pass_.against_motion = motion.against;
    // Weaker evidence under the memory (the colour tier) must hold for
    // twice as many passes: the target walking fully back into view, not a
    // glimpse of it (or of someone in its clothes) past an occluder. (The
    // impostor tier, off by default, was measured with the plain count.)
    // (Rule 2 by the clothes alone, on strict rule 3, counts as weak too.)
    const bool weak = pass_.colour_tier || pass_.by_clothes;
    const std::int64_t needed = params_.rules.confirm_passes * (weak ? 2 : 1);
    if (motion.against) {
      // Not her: confirmed again from scratch, were it still a candidate.
      pass_.accepted = false;
      pending_.reset();
      pending_sights_.clear();
      confirmations_ = 0;
    } else if (confirmations_ >= needed && gate_swept && (!motion.applies || motion.judged)) {
      const core::Box box = candidate_box(best);
      if (!person_confirms(frame, box)) {
        pending_.reset();
        confirmations_ = 0;
      } else if (appearance_.resume(frame, box)) {
        // The memory answered it weakly (a new pose the clothes vouched
        // for): handed back as it is, the tracker loses it within frames.
        const bool relearnt = weak && params_.rules.relearn_weak_resume && appearance_.relearn(frame, box);
        require_person_ = false;
        // Her place at the last hit before this loss is not where she is
        // now (walk_back_m waits for the next hits); her walk is still the
        // last known one (walk_confirm_s, judged with its age).
        walk_stale_since_s_ = at_loss_.t_s;
        lost_ = false;
        // A retrained filter answers at its own levels, not at those of the
        // model before the loss: they are learnt again, as after a scale
        // re-anchor (rescaled()). Carried over, the old levels (the
        // long-term eval's PETS, seed 2 without ego-motion: a peak level of
        // 0.61 where the new filter's own is 0.66) put the relative-weakness
        // bar under the peak of a box the walker had walked out from under
        // (0.39), and the box stayed on the background to the end.
        if (relearnt) {
          loss_.rebase(box);
        } else {
          loss_.restart();
        }
        presence_.restart();
        last_box_ = box;
        velocity_x_px_ = velocity_y_px_ = 0.0;
        scene_velocity_x_px_ = 0.0;
        motion_heading_px_.reset();
        pending_.reset();
        found = box;
      }
    }
  } else {
    pending_.reset();
    pending_sights_.clear();
    confirmations_ = 0;
  }
  pass_.ms = pass_elapsed_ms();
  return found;
}

void Redetector::sight_pending(const cv::Mat& frame, const Scored& s, double seconds_lost, double ego_px) {
  const core::Box box = candidate_box(s);
  const std::optional<double> distance = distance_of(box, frame.size());
  if (!depth_ || !(depth_->fx_px > 0.0) || !distance || frame.cols <= 0) return;
  if (pending_sights_.size() == kSightCapacity) pending_sights_.erase(pending_sights_.begin());
  const double fx = fx_for(frame.size());
  // The pinhole as ground_of(): left of the optical axis by this x the distance ahead.
  const double left = (0.5 * static_cast<double>(frame.cols) - box.center().x_px) / fx;
  pending_sights_.push_back({seconds_lost, robot_, (at_loss_.heading_px + ego_px) / fx + std::atan(left),
                             *distance * std::hypot(1.0, left)});
}

Redetector::MotionVerdict Redetector::judge_motion(double seconds_lost) const noexcept {
  const auto& rules = params_.rules;
  MotionVerdict v;
  if (!(rules.walk_confirm_s > 0.0) || !last_hit_ || !ground_walk_ || pending_sights_.empty()) return v;
  const double speed = std::hypot(ground_walk_->x_m, ground_walk_->y_m);
  if (!(speed >= rules.walk_min_speed_m_s) || !(speed > 0.0)) return v;
  v.applies = true;
  v.span_s = pending_sights_.back().t_s - pending_sights_.front().t_s;
  if (v.span_s < rules.walk_confirm_s) return v;
  v.judged = true;
  // Its places at one range (the sightings' mean) on their bearings: along
  // the line of sight a box height is too noisy for a velocity over half a
  // second (and a probe's height is the memory's, not the candidate's),
  // across it the bearing is sharp. The robot's own travel and turn are in
  // the places (its odometry), so a still person stays put.
  const auto n = static_cast<double>(pending_sights_.size());
  double range = 0.0, t_mean = 0.0, bearing = 0.0;
  for (const Sight& s : pending_sights_) {
    range += s.range_m / n;
    t_mean += s.t_s / n;
    bearing += s.bearing_rad / n;
  }
  double sx = 0.0, sy = 0.0, st = 0.0;
  for (const Sight& s : pending_sights_) {
    const double dt = s.t_s - t_mean;
    sx += dt * (s.robot.x_m + range * std::cos(s.bearing_rad));
    sy += dt * (s.robot.y_m + range * std::sin(s.bearing_rad));
    st += dt * dt;
  }
  if (!(st > 0.0)) return v;
  // Least squares over the passes, then its part across the mean line of
  // sight (along it the one range and the robot's travel toward it leave
  // nothing of the candidate's own motion).
  const double across_x = -std::sin(bearing);
  const double across_y = std::cos(bearing);
  const double across = (sx / st) * across_x + (sy / st) * across_y;
  v.velocity = {across * across_x, across * across_y};
  // Her walk's direction, and its part across the same line of sight.
  const double wx = ground_walk_->x_m / speed;
  const double wy = ground_walk_->y_m / speed;
  v.along_m_s = v.velocity.x_m * wx + v.velocity.y_m * wy;
  const double her_across = ground_walk_->x_m * across_x + ground_walk_->y_m * across_y;
  const double since_hit_s = std::max(0.0, seconds_lost + (at_loss_.t_s - last_hit_->t_s));
  const double changed = std::abs(across - her_across);
  v.against = v.along_m_s < -rules.walk_against_m_s ||
              changed > rules.walk_noise_m_s + rules.walk_turn_m_s2 * since_hit_s;
  return v;
}

}  // namespace followd::redetect
