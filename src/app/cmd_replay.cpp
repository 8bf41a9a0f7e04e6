// SPDX-License-Identifier: Apache-2.0
// `followd replay SOURCE --init x,y,w,h`: the guider on a recorded clip with
// a simulated drive; one JSON line per frame; an optional annotated video.
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "app/commands.hpp"
#include "app/guider_stack.hpp"
#include "app/hardware.hpp"
#include "app/pipeline.hpp"
#include "core/spsc_ring.hpp"
#include "hal/sim/stepped_clock.hpp"

namespace followd::app {
namespace {

struct ReplayOptions {
  std::string source;
  std::string init;  ///< "x,y,w,h"
  bool realtime = false;
  bool fast = false;
  bool deterministic = false;
  double fps = 0.0;
  std::string out_path;
  std::string video_path;
  std::string summary_path;
};

core::Box parse_box(const std::string& text) {
  std::stringstream ss(text);
  double v[4];
  char comma = 0;
  for (int i = 0; i < 4; ++i) {
    if (!(ss >> v[i])) throw std::runtime_error("--init must be x,y,w,h (pixels, 0-based): " + text);
    if (i < 3 && !(ss >> comma && comma == ','))
      throw std::runtime_error("--init must be x,y,w,h (pixels, 0-based): " + text);
  }
  const core::Box b{v[0], v[1], v[2], v[3]};
  if (!b.valid()) throw std::runtime_error("--init needs a positive width and height: " + text);
  return b;
}

std::string json_line(const FrameRecord& r, core::Timestamp t0) {
  nlohmann::json j;
  j["stamp_ns"] = core::to_ns(r.capture);
  j["t_s"] = std::round(core::to_seconds(r.capture - t0) * 1e6) / 1e6;
  j["frame"] = r.frame_seq;
  j["state"] = std::string(guider::to_string(r.state));
  if (r.measurement.state != core::TargetState::kNone) {
    const core::Box& b = r.measurement.box;
    j["box"] = {b.x_px, b.y_px, b.w_px, b.h_px};
    j["confidence"] = r.measurement.peak;
  } else {
    j["box"] = nullptr;
    j["confidence"] = nullptr;
  }
  j["v"] = r.twist.linear_m_s;
  j["w"] = r.twist.angular_rad_s;
  j["wheels"] = {r.wheels.left_rad_s, r.wheels.right_rad_s};
  j["stop_reason"] = r.stop_reason != nullptr ? nlohmann::json(r.stop_reason) : nullptr;
  j["latency_ms"] = std::round(core::to_seconds(r.command - r.capture) * 1e6) / 1e3;
  return j.dump();
}

/// One annotated-video frame, taken on the vision thread.
struct VideoFrame {
  cv::Mat image;  ///< a copy: the camera may reuse its buffer
  cv::Mat mask;   ///< the tracker's screening mask (feature grid), empty when none
  guider::VisionOutput vision{};
};

/// The TCB mask as a heat overlay over the tracker's sample window (the box
/// centre, `padding` times the box), so one sees what the filter weights.
void draw_mask(cv::Mat& img, const cv::Mat& mask, const core::Box& box, double padding) {
  if (mask.empty() || !box.valid()) return;
  const core::Point2 c = box.center();
  const cv::Rect window(static_cast<int>(std::lround(c.x_px - 0.5 * padding * box.w_px)),
                        static_cast<int>(std::lround(c.y_px - 0.5 * padding * box.h_px)),
                        static_cast<int>(std::lround(padding * box.w_px)),
                        static_cast<int>(std::lround(padding * box.h_px)));
  const cv::Rect visible = window & cv::Rect(0, 0, img.cols, img.rows);
  if (visible.empty()) return;
  cv::Mat m8, heat;
  mask.convertTo(m8, CV_8U, 255.0);
  cv::resize(m8, m8, window.size(), 0, 0, cv::INTER_LINEAR);
  cv::applyColorMap(m8, heat, cv::COLORMAP_JET);
  cv::Mat roi = img(visible);
  cv::addWeighted(roi, 0.6, heat(visible - window.tl()), 0.4, 0.0, roi);
}

void annotate(cv::Mat& img, const guider::VisionOutput& v) {
  const core::Measurement& m = v.measurement;
  const cv::Scalar colour =
      v.state == guider::State::kFollow ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 160, 255);
  if (m.state != core::TargetState::kNone)
    cv::rectangle(img, cv::Rect2d(m.box.x_px, m.box.y_px, m.box.w_px, m.box.h_px), colour, 2);
  cv::putText(img, fmt::format("{}  frame {}  peak {:.2f}", guider::to_string(v.state), m.frame_seq, m.peak),
              {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, colour, 2);
}

int run_replay(const GlobalOptions& g, const ReplayOptions& o) {
  Config cfg = load_effective_config(g);
  cfg.camera_source.backend = "replay";
  cfg.camera_source.replay_path = o.source;
  if (o.fps > 0) cfg.camera_source.replay_fps = o.fps;
  cfg.camera_source.replay_paced = !o.fast || o.deterministic;
  cfg.drive.backend = "sim";
  if (cfg.range.backend != "sim") cfg.range.backend = "none";
  const core::Box init = parse_box(o.init);

  // Deterministic: one thread on simulated time. Otherwise the threaded
  // pipeline on the monotonic clock (no real-time scheduling in replay).
  hal::sim::SteppedClock stepped;
  hal::MonotonicSystemClock wall;
  hal::Clock& clock = o.deterministic ? static_cast<hal::Clock&>(stepped) : wall;
  Hardware hw = make_hardware(cfg, clock);
  GuiderStack guider(cfg, {*hw.camera, *hw.drive, hw.range.get(), clock});
  Pipeline& pipeline = guider.pipeline();
  std::string error;
  if (!pipeline.bring_up(error)) {
    spdlog::error("replay: {}", error);
    return 1;
  }
  if (guider::Refusal r = pipeline.command({guider::CommandKind::kStart, true, init})) {
    spdlog::error("replay: --init refused: {}", r);
    return 1;
  }

  std::ofstream out;
  if (!o.out_path.empty()) {
    out.open(o.out_path);
    if (!out) throw std::runtime_error("cannot write " + o.out_path);
  }
  // The annotated video: frames, outputs and masks are taken on the vision
  // thread (the only one that may touch the tracker) and written here.
  cv::VideoWriter video;
  core::SpscRing<VideoFrame, 64> video_frames;
  if (!o.video_path.empty()) {
    const track::Tracker& tracker = guider.tracker();
    pipeline.set_frame_observer(
        [&video_frames, &tracker](const hal::Frame& f, const guider::VisionOutput& v) {
          const cv::Mat mask = v.state == guider::State::kFollow ? tracker.mask() : cv::Mat();
          (void)video_frames.push(VideoFrame{f.image.clone(), mask, v});
        });
  }
  const auto write_video = [&] {
    VideoFrame f;
    while (video_frames.try_pop(f)) {
      draw_mask(f.image, f.mask, f.vision.measurement.box, cfg.tracker.padding);
      annotate(f.image, f.vision);
      if (!video.isOpened() && !video.open(o.video_path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                                           cfg.camera.rate_hz, f.image.size()))
        throw std::runtime_error("cannot write video " + o.video_path);
      video.write(f.image);
    }
  };
  std::optional<core::Timestamp> t0;
  std::uint64_t lines = 0;
  std::map<std::string, std::uint64_t> states;
  const auto drain = [&] {
    FrameRecord r;
    while (pipeline.pop_record(r)) {
      if (!t0) t0 = r.capture;
      ++states[std::string(guider::to_string(r.state))];
      ++lines;
      if (out.is_open()) out << json_line(r, *t0) << '\n';
    }
    guider::Transition t;
    while (pipeline.pop_transition(t))
      spdlog::info("state {} -> {} (frame {}): {}", guider::to_string(t.from), guider::to_string(t.to),
                   t.frame_seq, t.reason);
  };

  if (o.deterministic) {
    // Step until the clip is over and the servo has acted on the last frame.
    int after_end = 0;
    while (after_end < 2) {
      (void)pipeline.step();
      write_video();
      drain();
      if (hw.camera->end_of_stream()) ++after_end;
    }
  } else {
    std::vector<core::RtReport> reports;
    pipeline.start_threads(cfg.daemon.threads, /*realtime=*/false, reports);
    // Done when the clip is over, no captured frame waits for the worker and
    // no record arrived for a while (frames dropped by the ring and frames
    // replaced within one servo period have no line, so counts need not match).
    std::uint64_t seen = 0;
    core::Timestamp quiet_since = wall.now();
    for (;;) {
      wall.sleep_until(wall.now() + std::chrono::milliseconds(20));
      write_video();
      drain();
      if (lines != seen) {
        seen = lines;
        quiet_since = wall.now();
      }
      if (pipeline.capture_finished() && pipeline.frames_queued() == 0 &&
          wall.now() - quiet_since > std::chrono::milliseconds(200))
        break;
    }
    pipeline.stop_threads();
    write_video();
    drain();
  }
  const PipelineStatus s = pipeline.status();
  const ShutdownReport shutdown = pipeline.shut_down();
  nlohmann::json summary = {
      {"source", o.source},
      {"mode", o.deterministic ? "deterministic" : (o.fast ? "fast" : "realtime")},
      {"frames_captured", s.frames_captured},
      {"frames_processed", s.frames_processed},
      {"frames_dropped", s.frames_dropped},
      {"lines", lines},
      {"states", states},
      {"capture_to_command_ms",
       {{"p50", s.latency_p50_ms}, {"p99", s.latency_p99_ms}, {"max", s.latency_max_ms}}},
      {"capture_to_measurement_ms", {{"p50", s.vision_p50_ms}, {"p99", s.vision_p99_ms}}},
      {"servo_jitter_ms", {{"p50", s.jitter_p50_ms}, {"p99", s.jitter_p99_ms}, {"max", s.jitter_max_ms}}},
      {"redetect_pass_ms",
       {{"passes", s.search_passes},
        {"p50", s.search_p50_ms},
        {"p99", s.search_p99_ms},
        {"max", s.search_max_ms}}},
      {"video_frames_dropped", video_frames.dropped()},
      {"servo_cycles", s.servo_cycles},
      {"servo_overruns", s.servo_overruns},
      {"shutdown", shutdown.summary}};
  std::cerr << summary.dump() << '\n';
  if (!o.summary_path.empty()) std::ofstream(o.summary_path) << summary.dump(2) << '\n';
  return 0;
}

}  // namespace

void add_replay_command(CLI::App& app, const GlobalOptions& g, CommandRunner& run) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* sub = app.add_subcommand("replay",
                                     "run the guider on a video file or OTB folder "
                                     "with a simulated drive");
  sub->fallthrough();
  sub->add_option("source", o->source, "video file or OTB sequence folder")
      ->required()
      ->check(CLI::ExistingPath);
  sub->add_option("--init", o->init, "initial target box x,y,w,h (pixels, 0-based)")->required();
  auto* rt = sub->add_flag("--realtime", o->realtime, "pace frames at the recorded rate (default)");
  sub->add_flag("--fast", o->fast,
                "deliver frames as fast as they are taken (threaded: newer frames "
                "replace unprocessed ones)")
      ->excludes(rt);
  sub->add_flag("--deterministic", o->deterministic,
                "step all stages in one thread on simulated time: identical output on every run");
  sub->add_option("--fps", o->fps, "frame rate of an image folder (default: camera.source.replay_fps)");
  sub->add_option("--out", o->out_path, "JSON lines, one per frame");
  sub->add_option("--video", o->video_path, "annotated video: box, state, the tracker's TCB mask (MP4)");
  sub->add_option("--summary", o->summary_path, "summary JSON (latencies, jitter, counters)");
  sub->callback([&g, &run, o] { run = [&g, o] { return run_replay(g, *o); }; });
}

}  // namespace followd::app
