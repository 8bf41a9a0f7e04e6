// SPDX-License-Identifier: Apache-2.0
// Micro-benchmarks of the tracker's stages on a 24x50-cell sample (a
// pedestrian box of about 40x80 px with padding 2.5, cell 4 px).
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "track/correlation.hpp"
#include "track/features.hpp"
#include "track/kcf_tracker.hpp"
#include "track/sample.hpp"
#include "track/scale_filter.hpp"
#include "track/tcb.hpp"

namespace {

using namespace followd::track;

const cv::Size kGrid(24, 50);

cv::Mat noise_patch(cv::Size size) {
  cv::Mat m(size, CV_8UC3);
  cv::RNG rng(1);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, cv::Size(0, 0), 2.0);
  return m;
}

void BM_features_fhog_lab(benchmark::State& state) {
  const cv::Mat patch = noise_patch({kGrid.width * 4 + 2, kGrid.height * 4 + 2});
  FeatureConfig cfg;
  std::vector<cv::Mat> out;
  FhogScratch s;
  for (auto _ : state) {
    extract_features(patch, kGrid, cfg, ColourHistogram{}, out, s);
    benchmark::DoNotOptimize(out.front().data);
  }
}
BENCHMARK(BM_features_fhog_lab);

void BM_fft_and_gaussian_correlation(benchmark::State& state) {
  const cv::Mat patch = noise_patch({kGrid.width * 4 + 2, kGrid.height * 4 + 2});
  FeatureConfig cfg;
  std::vector<cv::Mat> feats;
  FhogScratch fs;
  extract_features(patch, kGrid, cfg, ColourHistogram{}, feats, fs);
  cv::Mat window;
  cv::createHanningWindow(window, kGrid, CV_32F);
  std::vector<cv::Mat> xf;
  std::vector<cv::Mat> zf;
  cv::Mat tmp;
  windowed_spectra(feats, window, xf, tmp);
  const double xx = spectral_energy(xf);
  CorrelationScratch cs;
  cv::Mat kf;
  cv::Mat alphaf;
  cv::Mat response;
  train_alpha(gaussian_label_spectrum(kGrid, 1.0), xf.front(), 1e-4, alphaf);
  for (auto _ : state) {
    // One detection: forward DFTs of the sample, kernel, inverse DFT.
    windowed_spectra(feats, window, zf, tmp);
    kernel_correlation(Kernel{}, xf, xx, zf, spectral_energy(zf), kf, cs);
    response_map(alphaf, kf, response, tmp);
    benchmark::DoNotOptimize(find_peak(response, 2).value);
  }
}
BENCHMARK(BM_fft_and_gaussian_correlation);

// Sampling a KCF window that is down-sampled by more than 1.5 (a person
// close to the camera). Arg: 0 = window inside the 640x480 frame (target
// 60x160 px, window 150x400 -> patch 98x258), 1 = a close person (target
// 110x390, window 275x975 crossing the top and bottom border -> patch
// 82x322). BM_sample_window_getrectsubpix is the previous implementation
// (full-resolution sub-pixel copy, then area resize) for the ratio.
struct WindowCase {
  followd::core::Point2 center;
  cv::Size2d window;
  cv::Size patch;
};
WindowCase window_case(int arg) {
  return arg == 0 ? WindowCase{{320.3, 240.7}, {150.0, 400.0}, {98, 258}}
                  : WindowCase{{320.3, 250.7}, {275.0, 975.0}, {82, 322}};
}

void BM_sample_window(benchmark::State& state) {
  const cv::Mat frame = noise_patch({640, 480});
  const WindowCase c = window_case(static_cast<int>(state.range(0)));
  SampleScratch s;
  cv::Mat patch;
  for (auto _ : state) {
    sample_window(frame, c.center, c.window, c.patch, s, patch);
    benchmark::DoNotOptimize(patch.data);
  }
}
BENCHMARK(BM_sample_window)->Arg(0)->Arg(1);

void BM_sample_window_getrectsubpix(benchmark::State& state) {
  const cv::Mat frame = noise_patch({640, 480});
  const WindowCase c = window_case(static_cast<int>(state.range(0)));
  const double sx = c.window.width / (c.patch.width - 2);
  const double sy = c.window.height / (c.patch.height - 2);
  const cv::Size src(static_cast<int>(std::lround(c.patch.width * sx)),
                     static_cast<int>(std::lround(c.patch.height * sy)));
  cv::Mat full;
  cv::Mat patch;
  for (auto _ : state) {
    cv::getRectSubPix(
        frame, src,
        cv::Point2f(static_cast<float>(c.center.x_px - 0.5), static_cast<float>(c.center.y_px - 0.5)), full);
    cv::resize(full, patch, c.patch, 0.0, 0.0, cv::INTER_AREA);
    benchmark::DoNotOptimize(patch.data);
  }
}
BENCHMARK(BM_sample_window_getrectsubpix)->Arg(0)->Arg(1);

/// The TCB's input: a noise patch at twice the grid, in Lab scaled to [0, 1].
struct TcbInput {
  cv::Size work{kGrid.width * 2, kGrid.height * 2};
  cv::Mat lab;
  TcbParams params;
  TcbInput() { noise_patch(work).convertTo(lab, CV_32FC3, 1.0 / 255.0); }
  /// A stability map that has seen the patch `frames` times.
  [[nodiscard]] StabilityMap map_after(int frames) const {
    StabilityMap map;
    for (int k = 0; k < frames; ++k) map.push(lab, params);
    return map;
  }
  /// The prior's extent (the box inside the padded window).
  [[nodiscard]] cv::Size2d prior() const { return {work.width / 2.5, work.height / 2.5}; }
};

void BM_stability_map(benchmark::State& state) {
  const TcbInput in;
  StabilityMap map;
  for (auto _ : state) {
    map.push(in.lab, in.params);
    benchmark::DoNotOptimize(map.map().data);
  }
}
BENCHMARK(BM_stability_map);

void BM_tcb_update_and_mask(benchmark::State& state) {
  const TcbInput in;
  const StabilityMap map = in.map_after(3);
  ContourBand band = prior_band(in.work, in.prior());
  band.from_prior = false;
  for (auto _ : state) {
    update_band(map.map(), in.params, band);
    benchmark::DoNotOptimize(render_mask(band, in.work, kGrid, 0.5, 1.0).data);
  }
}
BENCHMARK(BM_tcb_update_and_mask);

void BM_tcb_extraction(benchmark::State& state) {
  const TcbInput in;
  const StabilityMap map = in.map_after(3);
  ContourBand band;
  for (auto _ : state) {
    benchmark::DoNotOptimize(extract_band(map.map(), in.prior(), in.params, band));
  }
}
BENCHMARK(BM_tcb_extraction);

// A 640x480 frame with a 40x80 px target moving 1 px per frame to the right
// (alternating between two frames so the tracker always has work to do).
std::vector<cv::Mat> moving_target_frames() {
  const cv::Mat background = noise_patch({640, 480});
  const cv::Mat target = noise_patch({40, 80}) * 0.5 + cv::Scalar(60, 120, 180);
  std::vector<cv::Mat> frames;
  for (int dx = 0; dx < 2; ++dx) {
    cv::Mat f = background.clone();
    target.copyTo(f(cv::Rect(300 + dx, 200, 40, 80)));
    frames.push_back(f);
  }
  return frames;
}

// One full tracker update (detection, scale, training) of the shipped
// configuration; arg 0: scale filter off (followd-noscale), 1: on.
void BM_tracker_update(benchmark::State& state) {
  const std::vector<cv::Mat> frames = moving_target_frames();
  TrackerParams p;
  p.use_scale = state.range(0) != 0;
  KcfTracker tracker(p);
  if (!tracker.init(frames[0], {300.0, 200.0, 40.0, 80.0})) state.SkipWithError("init failed");
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.update(frames[++i % 2]).peak);
  }
}
BENCHMARK(BM_tracker_update)->Arg(0)->Arg(1);

// The scale filter alone: one estimate and one learn per frame.
void BM_scale_filter_estimate_and_learn(benchmark::State& state) {
  const std::vector<cv::Mat> frames = moving_target_frames();
  ScaleFilter filter;
  const ScaleFilterConfig cfg;
  filter.init(frames[0], {320.0, 240.0}, {40.0, 80.0}, cfg);
  for (auto _ : state) {
    filter.observe(frames[1], {321.0, 240.0}, {40.0, 80.0});
    benchmark::DoNotOptimize(filter.estimate({40.0, 80.0}));
    filter.learn({40.0, 80.0}, 0.025);
  }
}
BENCHMARK(BM_scale_filter_estimate_and_learn);

}  // namespace

BENCHMARK_MAIN();
