// SPDX-License-Identifier: Apache-2.0
// The simulator's human figures (sim/figure.hpp) are people to the daemon's
// people detector (OpenCV's HOG, trained on real pedestrians): the presence
// check finds them where it finds real people, so the simulator is honest
// about the presence check and re-detection. The block figures are the
// contrast: the same check almost never finds them, i.e. the check below
// can fail.
#include <filesystem>

#include <gtest/gtest.h>

#include "app/config.hpp"
#include "redetect/detector.hpp"
#include "redetect/fixed_cost_model.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/presence_check.hpp"
#include "sim/people_check.hpp"
#include "sim/scenario.hpp"
#include "track/kcf_tracker.hpp"

namespace followd::sim {
namespace {

const std::filesystem::path kSource(FOLLOWD_SOURCE_DIR);

struct Rate {
  int hits = 0, trials = 0;
  [[nodiscard]] double value() const { return trials > 0 ? static_cast<double>(hits) / trials : 0.0; }
};

/// Presence-check hit rate on `person` of quick.toml at `distance_m`:
/// standing, and walking away at 1.2 m/s at four gait phases.
Rate presence_rate(const std::string& figures, std::size_t person, double distance_m) {
  const app::Config cfg = app::load_config(kSource / "config/followd.toml");
  Scenario s = load_scenario(kSource / "tools/sim/scenarios/quick.toml");
  s.figures = figures;
  Rate r;
  for (const Placement& where : {Placement{distance_m, 0.0, 0.0, 0.0}, Placement{distance_m, 0.0, 1.2, 0.0},
                                 Placement{distance_m, 0.0, 1.2, 0.25}, Placement{distance_m, 0.0, 1.2, 0.5},
                                 Placement{distance_m, 0.0, 1.2, 0.75}}) {
    const auto c = check_person(s, s.people[person], where, cfg);
    if (!c) continue;
    ++r.trials;
    r.hits += c->presence ? 1 : 0;
  }
  return r;
}

// Real people: presence hit rates 0.26-0.83 on OTB (followd-presence-eval,
// closing note of session 4). Measured here on main (followd-sim-detect,
// all ten scenarios' backgrounds and people, 7 poses each): human figures
// 0.90 (target) and 0.93 (distractors) at 2 m (feet just inside the
// image), 1.00 at 3, 4, 6 and 8 m, 0.00 at 1.5 m (feet cut off: HOG needs
// the whole person); block figures 0.00-0.11. The bound is the low end of
// real people's range that the brief asks for (>= 0.5) at every distance.
TEST(PeopleDetector, finds_human_figures_at_2_to_6_m_as_it_finds_real_people) {
  for (std::size_t person : {std::size_t{0}, std::size_t{1}})  // the target and the passer-by
    for (double d : {2.0, 3.0, 4.0, 6.0}) {
      const Rate r = presence_rate("human", person, d);
      ASSERT_EQ(r.trials, 5) << "person " << person << " at " << d << " m: all placements in view";
      EXPECT_GE(r.value(), 0.5) << "person " << person << " at " << d << " m";
    }
}

TEST(PeopleDetector, block_figures_are_rarely_found) {
  // Measured on quick.toml: 2 hits in 35 trials at 2-6 m (target 0.29 at
  // 4 m, 0.14 at 6 m; passer-by 0.14 at 4 m, else 0). Under half at
  // every distance, most distances none.
  Rate all;
  for (double d : {2.0, 3.0, 4.0, 6.0}) {
    const Rate r = presence_rate("blocks", 0, d);
    all.hits += r.hits;
    all.trials += r.trials;
  }
  EXPECT_EQ(all.trials, 20);
  EXPECT_LT(all.value(), 0.25);
}

/// The presence check's person heights over `checks` checks of one rendered
/// frame: the target of quick.toml standing at `distance_m`, the tracked box
/// `box_scale` x its true box (same centre), as the tracker's box grows
/// wrong. Returns {true height, the heights found, the anchor heights}.
struct Measured {
  double truth_h = 0.0;
  std::vector<double> found_h, anchor_h;
};
Measured presence_heights(double distance_m, double box_scale, int checks) {
  const app::Config cfg = app::load_config(kSource / "config/followd.toml");
  Scenario s = load_scenario(kSource / "tools/sim/scenarios/quick.toml");
  s.figures = "human";
  cv::Mat image;
  const auto c = check_person(s, s.people[0], Placement{distance_m, 0.0, 0.0, 0.0}, cfg, &image);
  Measured m;
  if (!c) return m;
  m.truth_h = c->truth.h_px;
  const core::Box box =
      core::Box::from_center(c->truth.center(), box_scale * c->truth.w_px, box_scale * c->truth.h_px);
  redetect::HogPeopleDetector hog(cfg.redetect.detector, cfg.redetect.rules.max_size_ratio);
  redetect::PresenceCheck presence(cfg.redetect.loss, hog);
  // The simulator's budget (FixedCostModel), not the wall clock: with
  // measured times the check's region shrinks on a loaded machine and the
  // heights found depend on the load (a failure at load ~14, 1.154 x).
  track::KcfTracker tracker(cfg.tracker);
  const redetect::KcfAppearance appearance(tracker);
  const redetect::FixedCostModel costs(hog, appearance);
  presence.set_cost_model(&costs);
  for (int f = 0; static_cast<int>(m.found_h.size()) < checks && f < 100 * checks; ++f) {
    const redetect::PresenceVerdict v = presence.update(image, box, f / 30.0);
    if (!v.checked) continue;
    m.found_h.push_back(v.person_h_px);
    m.anchor_h.push_back(v.anchor ? v.anchor->h_px : 0.0);
  }
  return m;
}

TEST(PresenceOnHumanFigures, box_too_large_is_re_anchored_near_the_figures_height) {
  // The human long walk, 40-60 s: the box 1.25-1.5x the figure, HOG told to
  // expect the box's height found the figure 0.82-0.90x the box (1.1-1.25x
  // the figure: it sits at the bottom of the scale pyramid, box /
  // max_size_ratio, and the windows merged around it are all larger), within
  // anchor_margin 0.2 of the box: the re-anchor never acted. Here, a box
  // 1.45x the standing figure, found with the pyramid at the box's height:
  // 1.18x the figure at 2.2 m and 4 m (0.81 of the box: no anchor), 1.16x at
  // 3 m (anchored at 1.16x). Centred on the last hit's height the checks find
  // 1.01-1.10x and anchor within 4 checks. (With the box right, HOG finds
  // this figure 0.99-1.14x its true box: its own bias, not corrected here.)
  for (const double d : {2.2, 3.0, 4.0}) {
    const Measured m = presence_heights(d, 1.45, 6);
    ASSERT_GT(m.truth_h, 0.0) << d << " m";
    ASSERT_EQ(m.found_h.size(), 6u) << d << " m";
    double anchor = 0.0;
    for (const double a : m.anchor_h)
      if (anchor == 0.0) anchor = a;
    EXPECT_NEAR(anchor / m.truth_h, 1.0, 0.15) << d << " m: first anchor (0: none)";
  }
}

}  // namespace
}  // namespace followd::sim
