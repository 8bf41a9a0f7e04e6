// SPDX-License-Identifier: Apache-2.0
#include "one_pass.hpp"

#include <chrono>

namespace followd::eval {

std::vector<core::Box> RunRecord::boxes() const {
  std::vector<core::Box> b;
  b.reserve(results.size());
  for (const auto& r : results) b.push_back(r.box);
  return b;
}

Scores RunRecord::scores(const std::vector<core::Box>& truth) const {
  Scores s = score(boxes(), truth);
  const double updates = results.empty() ? 0.0 : static_cast<double>(results.size() - 1);
  s.fps = update_seconds > 0.0 ? updates / update_seconds : 0.0;
  return s;
}

RunRecord run_one_pass(track::Tracker& tracker, const Sequence& seq) {
  RunRecord rec;
  rec.results.reserve(seq.frames.size());
  rec.init_ok = tracker.init(seq.frames.front(), seq.truth.front());
  rec.results.push_back(track::TrackResult{seq.truth.front(), 1.0, 0.0, !rec.init_ok});
  using Clock = std::chrono::steady_clock;
  Clock::duration spent{};
  for (std::size_t k = 1; k < seq.frames.size(); ++k) {
    const auto t0 = Clock::now();
    track::TrackResult r = tracker.update(seq.frames[k]);
    spent += Clock::now() - t0;
    rec.results.push_back(r);
  }
  rec.update_seconds = std::chrono::duration<double>(spent).count();
  return rec;
}

}  // namespace followd::eval
