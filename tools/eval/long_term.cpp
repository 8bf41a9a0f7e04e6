// SPDX-License-Identifier: Apache-2.0
#include "long_term.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/statistics.hpp"
#include "redetect/detector.hpp"
#include "redetect/fixed_cost_model.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/redetector.hpp"
#include "sequence.hpp"
#include "track/factory.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::eval {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

core::Box in_crop(const core::Box& b, int offset) { return {b.x_px - offset, b.y_px, b.w_px, b.h_px}; }

bool fully_outside(const core::Box& b, int offset, int crop_w) {
  return b.right_px() <= offset || b.x_px >= offset + crop_w;
}

bool fully_inside(const core::Box& b, int offset, int crop_w) {
  return b.x_px >= offset && b.right_px() <= offset + crop_w;
}

}  // namespace

CameraPlan plan_camera(const std::vector<core::Box>& truth, cv::Size frame, const LongTermOptions& opt,
                       std::uint64_t seed) {
  CameraPlan plan;
  const int n = static_cast<int>(truth.size());
  const int w = frame.width;
  plan.crop_w = std::clamp(static_cast<int>(std::lround(opt.crop_fraction * w)), 1, w);
  const int max_offset = w - plan.crop_w;
  const double speed = std::max(2.0, opt.pan_fraction_per_frame * w);
  const auto follow = [&](int t) {
    return std::clamp(
        static_cast<int>(std::lround(truth[static_cast<std::size_t>(t)].center().x_px - 0.5 * plan.crop_w)),
        0, max_offset);
  };
  // Where the camera must be to keep the target outside with a margin.
  const auto hold = [&](int t, bool right) {
    const auto& b = truth[static_cast<std::size_t>(t)];
    const double margin = 0.05 * plan.crop_w;
    return right ? static_cast<int>(std::ceil(b.right_px() + margin))
                 : static_cast<int>(std::floor(b.x_px - margin - plan.crop_w));
  };
  const auto feasible = [&](int from, int to, bool right) {
    for (int t = from; t < std::min(to, n); ++t) {
      const int o = hold(t, right);
      if (o < 0 || o > max_offset) return false;
    }
    return to <= n;
  };
  std::mt19937_64 rng(seed);
  const auto uniform = [&](int lo, int hi) {
    return lo + static_cast<int>(rng() % static_cast<std::uint64_t>(hi - lo + 1));
  };
  const int pan_frames = static_cast<int>(std::ceil(plan.crop_w / speed)) + 1;
  const int absent = static_cast<int>(opt.absent_frames);

  enum class Phase { kFollow, kAway, kAbsent, kBack };
  Phase phase = Phase::kFollow;
  int next_event = uniform(20, 35);
  double o = follow(0);
  OutOfViewEvent ev;
  int absent_left = 0;
  plan.offset_px.resize(static_cast<std::size_t>(n));
  for (int t = 0; t < n; ++t) {
    const auto& b = truth[static_cast<std::size_t>(t)];
    switch (phase) {
      case Phase::kFollow:
        o = follow(t);
        if (t >= next_event) {
          // The whole event must fit: pan away, K absent frames, pan back,
          // the recovery window; the target must be keepable outside.
          const int end = t + pan_frames + absent + pan_frames + opt.recovery_window;
          const bool first_right = (rng() & 1U) != 0U;
          std::optional<bool> dir;
          for (bool right : {first_right, !first_right}) {
            // The absence starts once the pan has reached the hold position.
            const int reach = static_cast<int>(std::ceil(std::abs(hold(t, right) - o) / speed));
            if (!dir && feasible(t + reach, t + reach + absent, right)) dir = right;
          }
          if (dir && end < n) {
            ev = OutOfViewEvent{};
            ev.pan_start = t;
            ev.pan_right = *dir;
            phase = Phase::kAway;
          } else {
            next_event = t + 5;  // try again a little later
          }
        }
        break;
      case Phase::kAway: {
        o += ev.pan_right ? speed : -speed;
        // A target walking with the pan is never left behind: give up the event.
        if (t - ev.pan_start > 3 * pan_frames) {
          ev.absent_begin = -1;
          phase = Phase::kBack;
        }
        break;
      }
      case Phase::kAbsent: {
        // Stay put unless the target walks back into view: then move away.
        const double h = hold(t, ev.pan_right);
        o = ev.pan_right ? std::max(o, h) : std::min(o, h);
        break;
      }
      case Phase::kBack: {
        const double target = follow(t);
        o = std::abs(target - o) <= speed ? target : o + (target > o ? speed : -speed);
        break;
      }
    }
    o = std::clamp(o, 0.0, static_cast<double>(max_offset));
    const int oi = static_cast<int>(std::lround(o));
    plan.offset_px[static_cast<std::size_t>(t)] = oi;
    const bool outside = fully_outside(b, oi, plan.crop_w);
    if (phase == Phase::kAway && outside) {
      phase = Phase::kAbsent;
      ev.absent_begin = t;
      absent_left = absent;
    }
    if (phase == Phase::kAbsent) {
      if (outside) --absent_left;
      if (absent_left <= 0 || !outside) {
        ev.absent_end = t + 1;
        phase = Phase::kBack;
      }
    } else if (phase == Phase::kBack && ev.back_in_view < 0 && fully_inside(b, oi, plan.crop_w)) {
      ev.back_in_view = t;
    }
    if (phase == Phase::kBack && ev.absent_begin < 0 && oi == follow(t)) {
      phase = Phase::kFollow;  // the abandoned event
      next_event = t + uniform(25, 45);
    }
    if (phase == Phase::kBack && ev.back_in_view >= 0 && oi == follow(t)) {
      plan.events.push_back(ev);
      phase = Phase::kFollow;
      next_event = t + uniform(25, 45);
    }
  }
  if (phase == Phase::kBack && ev.absent_begin >= 0 && ev.absent_end > 0) plan.events.push_back(ev);
  return plan;
}

namespace {

/// One tracker in long-term mode: a box or "lost" per frame.
class Entry {
 public:
  struct Output {
    std::optional<core::Box> box;  ///< nullopt: reports the target lost
    double ms = 0.0;
    bool redetecting = false;  ///< this frame was spent searching for a lost target
  };
  virtual ~Entry() = default;
  virtual bool init(const cv::Mat& frame, const core::Box& box) = 0;
  /// `pan_px`: camera offset change since the previous frame (right positive).
  virtual Output step(const cv::Mat& frame, int pan_px) = 0;
  /// Diagnostics of the last step; `truth` in `frame` (the crop) may be outside it.
  [[nodiscard]] virtual std::string trace(const cv::Mat& /*frame*/, const core::Box& /*truth*/) const {
    return {};
  }
};

class PeerEntry final : public Entry {
 public:
  explicit PeerEntry(std::unique_ptr<track::Tracker> t) : tracker_(std::move(t)) {}
  bool init(const cv::Mat& frame, const core::Box& box) override {
    lost_ = false;
    return tracker_->init(frame, box);
  }
  Output step(const cv::Mat& frame, int) override {
    Output out;
    out.redetecting = lost_;
    const auto t0 = Clock::now();
    const auto r = tracker_->update(frame);
    out.ms = ms_since(t0);
    lost_ = r.lost || !r.box.valid();
    if (!lost_) out.box = r.box;
    return out;
  }

 private:
  std::unique_ptr<track::Tracker> tracker_;
  bool lost_ = false;
};

/// followd's long-term loop: KcfTracker, LossDetector and Redetector as the
/// guider runs them.
class FollowdEntry final : public Entry {
 public:
  FollowdEntry(std::unique_ptr<track::Tracker> t, track::KcfTracker& kcf, const LongTermOptions& opt,
               bool use_ego)
      : owner_(std::move(t)),
        kcf_(kcf),
        appearance_(kcf),
        detector_(opt.redetect.detector, opt.redetect.rules.max_size_ratio),
        redetector_(opt.redetect, detector_, appearance_),
        cost_(detector_, appearance_),
        fps_(opt.fps),
        use_ego_(use_ego) {
    if (!opt.wall_clock_budget) redetector_.set_cost_model(&cost_);
  }
  bool init(const cv::Mat& frame, const core::Box& box) override {
    if (!kcf_.init(frame, box)) return false;
    redetector_.start(frame, box);
    return true;
  }
  Output step(const cv::Mat& frame, int pan_px) override {
    Output out;
    ++frames_;
    // The virtual camera is a robot turning in place: its heading is the
    // scene's shift (the pan moving right shifts it left), its travel 0, as
    // the guider passes its odometry; the variant without ego-motion has none.
    heading_px_ -= pan_px;
    if (!redetector_.lost()) {
      const auto t0 = Clock::now();
      if (use_ego_) kcf_.camera_moved({-static_cast<double>(pan_px), 0.0});
      const auto r = kcf_.update(frame);
      last_r_ = r;
      // The clock: presence check.
      const auto v = use_ego_ ? redetector_.on_tracking(frame, r, frames_ / fps_, heading_px_, 0.0)
                              : redetector_.on_tracking(frame, r, frames_ / fps_);
      out.ms = ms_since(t0);
      if (v.lost) last_cause_ = v.cause;
      if (!v.lost) {
        out.box = r.box;
        return out;
      }
      frames_lost_ = 0;
      ego_px_ = 0.0;
      return out;
    }
    // The camera moving right shifts the scene left in the image.
    ego_px_ -= pan_px;
    ++frames_lost_;
    out.redetecting = true;
    const auto t0 = Clock::now();
    out.box = redetector_.search(frame, frames_lost_ / fps_, use_ego_ ? ego_px_ : 0.0);
    out.ms = ms_since(t0);
    return out;
  }

 public:
  std::string trace(const cv::Mat& frame, const core::Box& truth) const override {
    const auto& p = redetector_.last_pass();
    // What the rules would say about the true target (a probe there outside
    // the pass and its budget): separates "never probed" from "rejected".
    std::string at_truth;
    if (redetector_.lost()) {
      const double seconds = frames_lost_ / fps_;
      const double ego = use_ego_ ? ego_px_ : 0.0;
      const auto show = [](const redetect::Assessment& a) {
        return fmt::format(
            "{:.3f}@{:.0f},{:.0f} psr {:.1f} ref {:.3f} {:.1f} col {:.2f} gate {} r3 {} ctx {:.2f} start "
            "{:.2f} tier {} imp {}",
            a.peak, a.center.x_px, a.center.y_px, a.psr, a.reference_peak, a.reference_psr, a.colour,
            a.in_gate, a.rule3, a.context, a.start_colour, a.colour_tier, a.impostor_tier);
      };
      if (truth.center().x_px >= 0.0 && truth.center().x_px < frame.cols) {
        at_truth += " | T " + show(redetector_.assess(frame, truth.center(), seconds, ego));
      }
      if (p.candidates > 0)
        at_truth += " | B " + show(redetector_.assess(frame, p.best_center, seconds, ego));
      const auto& m = redetector_.memory();
      at_truth += fmt::format(
          " | L ref {:.3f} {:.1f} col {:.2f} h {:.0f} aged {:.3f} {:.1f} loss {:.3f} {:.1f} imp {:.3f} mimp "
          "{:.3f} alike {:.3f}",
          m.reference_peak_level(), m.reference_psr_level(), m.colour_level(),
          m.frozen_box() ? m.frozen_box()->h_px : 0.0, m.aged_peak_level(), m.aged_psr_level(), p.threshold,
          p.psr_threshold, redetector_.impostor_level(), redetector_.memory_impostor_level(),
          redetector_.memory_alike_impostor_level());
    }
    return fmt::format(
               "pk {:.2f} psr {:.1f} tl {} | lost {} fl {} ego {:.0f} cand {} det {} best "
               "{:.3f}@{:.0f},{:.0f} psr "
               "{:.1f} thr {:.2f} {:.1f} ref {:.2f} col {:.2f} lvl {:.2f} ms {:.1f} gate {} acc {} alt {} "
               "clothes {} tier {} imp {} ru {:.3f} strip "
               "{},{} "
               "{}x{} "
               "last {:.0f},{:.0f} h {:.0f} cause {}",
               last_r_.peak, last_r_.psr, last_r_.lost, redetector_.lost(), frames_lost_, ego_px_,
               p.candidates, p.detections, p.best_peak, p.best_center.x_px, p.best_center.y_px, p.best_psr,
               p.threshold, p.psr_threshold, p.reference_peak, p.colour, p.colour_level, p.ms, p.best_in_gate,
               p.accepted, p.alternative, p.by_clothes, p.colour_tier, p.impostor_tier, p.runner_up,
               p.strip.x, p.strip.y, p.strip.width, p.strip.height, redetector_.last_box().center().x_px,
               redetector_.last_box().center().y_px, redetector_.last_box().h_px,
               redetect::to_string(last_cause_)) +
           at_truth;
  }

 private:
  std::unique_ptr<track::Tracker> owner_;
  track::KcfTracker& kcf_;
  redetect::KcfAppearance appearance_;
  redetect::HogPeopleDetector detector_;
  redetect::Redetector redetector_;
  redetect::FixedCostModel cost_;
  double fps_;
  bool use_ego_;
  int frames_ = 0;
  int frames_lost_ = 0;
  double ego_px_ = 0.0;
  double heading_px_ = 0.0;  ///< the virtual camera's heading as a scene shift, px
  track::TrackResult last_r_{};
  redetect::LossCause last_cause_ = redetect::LossCause::kNone;  ///< of the last loss (trace)
};

struct Tally {
  long frames = 0;
  long absent = 0;
  long absent_lost = 0;
  long false_acq = 0;
  long present = 0;
  long present_hit20 = 0;
  long events = 0;
  long recovered = 0;
  std::vector<double> recovery_frames;
  std::vector<double> redetect_ms;

  void add(const Tally& o) {
    frames += o.frames;
    absent += o.absent;
    absent_lost += o.absent_lost;
    false_acq += o.false_acq;
    present += o.present;
    present_hit20 += o.present_hit20;
    events += o.events;
    recovered += o.recovered;
    recovery_frames.insert(recovery_frames.end(), o.recovery_frames.begin(), o.recovery_frames.end());
    redetect_ms.insert(redetect_ms.end(), o.redetect_ms.begin(), o.redetect_ms.end());
  }
};

double ratio(long a, long b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 0.0; }

nlohmann::json metrics(const Tally& t) {
  return {{"absent_tnr", ratio(t.absent_lost, t.absent)},
          {"recovery_rate", ratio(t.recovered, t.events)},
          {"recovery_frames_median", followd::core::percentile(t.recovery_frames, 0.5)},
          {"false_acquisition_rate", ratio(t.false_acq, t.frames)},
          {"prec20_present", ratio(t.present_hit20, t.present)},
          {"ms_per_redetect_p50", followd::core::percentile(t.redetect_ms, 0.5)},
          {"ms_per_redetect_p95", followd::core::percentile(t.redetect_ms, 0.95)},
          {"frames", t.frames},
          {"absent_frames", t.absent},
          {"events", t.events}};
}

Tally run_one(Entry& entry, const Sequence& seq, const CameraPlan& plan, const LongTermOptions& lt) {
  Tally t;
  const int n = static_cast<int>(seq.frames.size());
  const int crop_h = seq.frames[0].rows;
  const auto crop = [&](int i) {
    return seq
        .frames[static_cast<std::size_t>(i)](
            cv::Rect(plan.offset_px[static_cast<std::size_t>(i)], 0, plan.crop_w, crop_h))
        .clone();
  };
  std::vector<std::optional<core::Box>> reported(static_cast<std::size_t>(n));
  const char* trace_name = std::getenv("FOLLOWD_LT_TRACE");
  const bool tracing = trace_name != nullptr && (seq.name == trace_name || std::string(trace_name) == "all");
  cv::Mat frame = crop(0);
  if (!entry.init(frame, in_crop(seq.truth[0], plan.offset_px[0]))) return t;
  reported[0] = in_crop(seq.truth[0], plan.offset_px[0]);
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int o = plan.offset_px[ui];
    if (i > 0) {
      frame = crop(i);
      const auto out = entry.step(frame, o - plan.offset_px[ui - 1]);
      reported[ui] = out.box;
      if (out.redetecting) t.redetect_ms.push_back(out.ms);
    }
    const core::Box& truth = seq.truth[ui];
    const core::Box truth_crop = in_crop(truth, o);
    // Visible part of the truth (the crop's columns), for IoU of a partly visible target.
    const core::Box visible = core::intersection(
        truth_crop, {0.0, truth_crop.y_px, static_cast<double>(plan.crop_w), truth_crop.h_px});
    ++t.frames;
    const auto& box = reported[ui];
    if (tracing) {
      fmt::print(stderr, "{} f{} o{} truth {:.0f},{:.0f} out {} box {} {}\n", seq.name, i + 1, o,
                 truth_crop.center().x_px, truth_crop.center().y_px, fully_outside(truth, o, plan.crop_w),
                 box ? fmt::format("{:.0f},{:.0f} h{:.0f}", box->center().x_px, box->center().y_px, box->h_px)
                     : std::string("-"),
                 entry.trace(frame, truth_crop));
    }
    if (fully_outside(truth, o, plan.crop_w)) {
      ++t.absent;
      if (!box) ++t.absent_lost;
      if (box) ++t.false_acq;
      continue;
    }
    if (box && core::iou(*box, visible) < 0.1) ++t.false_acq;
    if (fully_inside(truth, o, plan.crop_w)) {
      ++t.present;
      if (box && core::center_distance_px(*box, truth_crop) <= 20.0) ++t.present_hit20;
    }
  }
  for (const auto& ev : plan.events) {
    if (ev.back_in_view < 0) continue;
    ++t.events;
    for (int k = 0; k < lt.recovery_window && ev.back_in_view + k < n; ++k) {
      const int i = ev.back_in_view + k;
      const auto ui = static_cast<std::size_t>(i);
      const auto& box = reported[ui];
      if (box && core::iou(*box, in_crop(seq.truth[ui], plan.offset_px[ui])) >= 0.5) {
        ++t.recovered;
        t.recovery_frames.push_back(k);
        if (tracing)
          fmt::print(stderr, "{} event back f{}: recovered +{}\n", seq.name, ev.back_in_view + 1, k);
        break;
      }
      if (tracing && k + 1 == lt.recovery_window)
        fmt::print(stderr, "{} event back f{}: not recovered\n", seq.name, ev.back_in_view + 1);
    }
  }
  return t;
}

std::string budget_mode(const LongTermOptions& lt) {
  if (lt.wall_clock_budget) return "wall clock (the daemon's; decisions vary with the machine's load)";
  return redetect::FixedCostModel::describe();
}

std::uint64_t sequence_seed(std::uint64_t seed, const std::string& name) {
  return seed * 0x9E3779B97F4A7C15ULL ^ std::hash<std::string>{}(name);
}

}  // namespace

int run_long_term_eval(const EvalOptions& opt, const LongTermOptions& lt) {
  std::vector<std::string> names;
  for (const auto& name : opt.trackers) {
    names.push_back(name);
    auto probe_tracker = track::make_tracker(name, opt.params);
    if (dynamic_cast<track::KcfTracker*>(probe_tracker.get()) != nullptr) names.push_back(name + "-noego");
  }
  std::map<std::string, Tally> totals;
  nlohmann::json per_sequence = nlohmann::json::object();
  nlohmann::json events_json = nlohmann::json::object();
  int evaluated = 0;
  fmt::print("long-term: seed {}, crop {:.0f} % of the width, K = {} absent frames\n", lt.seed,
             100.0 * lt.crop_fraction, lt.absent_frames);
  fmt::print("budget: {}; ms columns are wall time\n", budget_mode(lt));
  for (const auto& dir : opt.sequence_dirs) {
    std::string error;
    const auto seq = load_sequence(dir, error);
    if (!seq) {
      fmt::print(stderr, "skip {}: {}\n", dir, error);
      continue;
    }
    const std::uint64_t seed = sequence_seed(lt.seed, seq->name);
    // A target in the middle of the frame cannot be left out of view by a
    // wide crop that stays inside the frame: narrow the crop until an event fits.
    LongTermOptions seq_lt = lt;
    CameraPlan plan;
    for (double fraction : {lt.crop_fraction, 0.5, 0.4}) {
      if (fraction > lt.crop_fraction) continue;
      seq_lt.crop_fraction = fraction;
      plan = plan_camera(seq->truth, seq->frames[0].size(), seq_lt, seed);
      if (!plan.events.empty()) break;
    }
    fmt::print("  {}: crop {} of {} px wide\n", seq->name, plan.crop_w, seq->frames[0].cols);
    auto& ej = events_json[seq->name];
    ej = nlohmann::json::array();
    per_sequence[seq->name]["crop_w"] = plan.crop_w;
    for (const auto& ev : plan.events) {
      fmt::print("  {}: seed {} event pan {} from frame {}, absent {}-{}, back in view {}\n", seq->name, seed,
                 ev.pan_right ? "right" : "left", ev.pan_start + 1, ev.absent_begin + 1, ev.absent_end,
                 ev.back_in_view + 1);
      ej.push_back({{"pan", ev.pan_right ? "right" : "left"},
                    {"pan_start", ev.pan_start + 1},
                    {"absent_first", ev.absent_begin + 1},
                    {"absent_last", ev.absent_end},
                    {"back_in_view", ev.back_in_view + 1}});
    }
    if (plan.events.empty()) fmt::print("  {}: no out-of-view event fits\n", seq->name);
    ++evaluated;
    for (const auto& name : names) {
      const bool noego = name.size() > 6 && name.ends_with("-noego");
      const std::string base = noego ? name.substr(0, name.size() - 6) : name;
      auto tracker = track::make_tracker(base, opt.params);
      std::unique_ptr<Entry> entry;
      if (auto* kcf = dynamic_cast<track::KcfTracker*>(tracker.get())) {
        entry = std::make_unique<FollowdEntry>(std::move(tracker), *kcf, lt, !noego);
      } else {
        entry = std::make_unique<PeerEntry>(std::move(tracker));
      }
      const Tally t = run_one(*entry, *seq, plan, seq_lt);
      totals[name].add(t);
      per_sequence[seq->name][name] = metrics(t);
    }
  }
  if (evaluated == 0) {
    fmt::print(stderr, "followd-eval --long-term: no sequence could be loaded\n");
    return 2;
  }
  nlohmann::json out;
  out["trackers"] = nlohmann::json::object();
  fmt::print("\n{:<20} {:>10} {:>9} {:>8} {:>9} {:>8} {:>8} {:>8}\n", "tracker", "absent_tnr", "recovery",
             "rec_fr", "false_acq", "prec20", "ms_p50", "ms_p95");
  for (const auto& name : names) {
    const auto m = metrics(totals[name]);
    out["trackers"][name] = m;
    fmt::print("{:<20} {:>10.3f} {:>9.3f} {:>8.1f} {:>9.4f} {:>8.3f} {:>8.1f} {:>8.1f}\n", name,
               m["absent_tnr"].get<double>(), m["recovery_rate"].get<double>(),
               m["recovery_frames_median"].get<double>(), m["false_acquisition_rate"].get<double>(),
               m["prec20_present"].get<double>(), m["ms_per_redetect_p50"].get<double>(),
               m["ms_per_redetect_p95"].get<double>());
  }
  out["sequences"] = per_sequence;
  out["events"] = events_json;
  out["options"] = {{"seed", lt.seed},
                    {"crop_fraction", lt.crop_fraction},
                    {"absent_frames", lt.absent_frames},
                    {"pan_fraction_per_frame", lt.pan_fraction_per_frame},
                    {"recovery_window", lt.recovery_window},
                    {"budget", lt.wall_clock_budget ? "wall clock" : "cost model"}};
  if (!opt.json_path.empty()) {
    std::ofstream f(opt.json_path);
    f << out.dump(2) << '\n';
    if (!f) {
      fmt::print(stderr, "cannot write {}\n", opt.json_path);
      return 2;
    }
  }
  return 0;
}

}  // namespace followd::eval
