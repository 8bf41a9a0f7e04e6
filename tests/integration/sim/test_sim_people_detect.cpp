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
#include "sim/people_check.hpp"
#include "sim/scenario.hpp"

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

}  // namespace
}  // namespace followd::sim
