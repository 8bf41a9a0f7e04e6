// SPDX-License-Identifier: Apache-2.0
// What the re-detector adds to a tracked frame (loss decision, memory
// snapshots, rule 2 in view's impostor probes), on followd's own tracker at
// 640x480 with a 60x150 px person, the presence check off (no clock):
//   build/bin/bench_redetect
// BM_tracked_frame/N: tracker update + Redetector::on_tracking with
// rules.impostor_probes = N; N minus 0 is the impostor probes' cost.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "redetect/detector.hpp"
#include "redetect/kcf_appearance.hpp"
#include "redetect/redetector.hpp"
#include "track/kcf_tracker.hpp"

namespace {

using namespace followd;

/// A blurred noise scene with a person-sized patch of coarser texture.
cv::Mat scene(const core::Box& person) {
  cv::Mat frame(480, 640, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(frame, cv::RNG::UNIFORM, 40, 220);
  cv::GaussianBlur(frame, frame, cv::Size(0, 0), 3.0);
  cv::Mat figure(static_cast<int>(person.h_px) / 10, static_cast<int>(person.w_px) / 10, CV_8UC3);
  rng.fill(figure, cv::RNG::UNIFORM, 0, 256);
  const cv::Rect at(static_cast<int>(person.x_px), static_cast<int>(person.y_px),
                    static_cast<int>(person.w_px), static_cast<int>(person.h_px));
  cv::resize(figure, frame(at), at.size(), 0, 0, cv::INTER_NEAREST);
  return frame;
}

/// Never called: the presence check is off without a clock.
class NoDetector final : public redetect::Detector {
 public:
  void detect(const cv::Mat&, const redetect::SearchRegion&, std::vector<redetect::Detection>& out) override {
    out.clear();
  }
};

void BM_tracked_frame(benchmark::State& state) {
  const core::Box person{290.0, 165.0, 60.0, 150.0};
  const cv::Mat frame = scene(person);
  track::KcfTracker tracker{track::TrackerParams{}};
  redetect::KcfAppearance appearance{tracker};
  NoDetector detector;
  redetect::RedetectParams params;
  params.rules.impostor_probes = state.range(0);
  redetect::Redetector rd{params, detector, appearance};
  if (!tracker.init(frame, person)) {
    state.SkipWithError("tracker init failed");
    return;
  }
  rd.start(frame, person);
  for (auto _ : state) {
    const track::TrackResult r = tracker.update(frame);
    const redetect::LossVerdict v = rd.on_tracking(frame, r);
    benchmark::DoNotOptimize(v);
    if (v.lost) {
      state.SkipWithError("target lost on a still frame");
      return;
    }
  }
  state.counters["memory_impostor_level"] = rd.memory_impostor_level();
}
BENCHMARK(BM_tracked_frame)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
