// SPDX-License-Identifier: Apache-2.0
// followd-v4l2-probe: captures N frames through hal::v4l2::V4l2Camera and
// reports count, negotiated size/format/rate, kernel timestamps, drops and
// device losses, as text on stdout and optionally JSON. It keeps grabbing
// (and re-opening an unplugged device) until N frames or the deadline.
//
//   followd-v4l2-probe --device /dev/video0 --format YUYV --size 640x480
//       --fps 30 --frames 60 --deadline-s 20 --json probe.json   (one line)
//
// Exit status: 0 when N frames of the negotiated size arrived with strictly
// increasing CLOCK_MONOTONIC kernel stamps, 1 when not (deadline, bad stamps), 2 when the device could not be
// configured before the deadline.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "hal/linux/v4l2_camera.hpp"

using followd::core::MonotonicClock;
using followd::core::to_ns;
using followd::hal::Status;

int main(int argc, char** argv) {
  CLI::App app{"Capture frames from a V4L2 device with followd's backend and report them"};
  followd::hal::CameraSourceParams p;
  std::string size = "640x480";
  int frames = 30;
  double deadline_s = 10.0;
  std::string json_path;
  bool quiet = false;
  bool strict_stamps = false;
  app.add_option("--device", p.device, "V4L2 device node")->capture_default_str();
  app.add_option("--format", p.pixel_format, "pixel format")
      ->check(CLI::IsMember({"YUYV", "MJPG"}))
      ->capture_default_str();
  app.add_option("--size", size, "WIDTHxHEIGHT")->capture_default_str();
  app.add_option("--fps", p.fps, "requested frame rate")
      ->check(CLI::Range(1.0, 240.0))
      ->capture_default_str();
  app.add_option("--buffers", p.buffers, "mmap buffers")->check(CLI::Range(3, 32))->capture_default_str();
  app.add_option("--frames", frames, "frames to capture")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  app.add_option("--deadline-s", deadline_s, "give up after this long (device losses included)")
      ->capture_default_str();
  app.add_option("--retry-ms", p.retry_initial_ms, "first re-open delay after a loss")->capture_default_str();
  app.add_option("--json", json_path, "write the report as JSON to this file ('-' for stdout)");
  app.add_flag("--quiet", quiet, "no per-frame lines");
  app.add_flag("--strict-stamps", strict_stamps, "fail when a kernel stamp lies after its dequeue time");
  CLI11_PARSE(app, argc, argv);
  if (std::sscanf(size.c_str(), "%dx%d", &p.width_px, &p.height_px) != 2 || p.width_px < 16 ||
      p.height_px < 16) {
    std::fprintf(stderr, "followd-v4l2-probe: --size must be WIDTHxHEIGHT, got '%s'\n", size.c_str());
    return 2;
  }
  p.retry_max_ms = std::max(p.retry_max_ms, p.retry_initial_ms);

  followd::hal::v4l2::V4l2Camera cam(p);
  nlohmann::json report;
  report["device"] = p.device;
  report["requested"] = {
      {"format", p.pixel_format}, {"width", p.width_px}, {"height", p.height_px}, {"fps", p.fps}};
  auto finish = [&](int code) {
    const auto& s = cam.stats();
    report["stats"] = {{"frames", s.frames},         {"dropped", s.dropped},
                       {"corrupt", s.corrupt},       {"losses", s.losses},
                       {"reconnects", s.reconnects}, {"non_monotonic_stamps", s.non_monotonic_stamps}};
    report["last_error"] = cam.last_error();
    report["exit_code"] = code;
    if (!json_path.empty()) {
      const std::string text = report.dump(2) + "\n";
      if (json_path == "-") {
        std::fputs(text.c_str(), stdout);
      } else {
        std::ofstream(json_path) << text;
      }
    }
    return code;
  };

  // The device may not exist yet (module still loading, camera not plugged):
  // retry until the deadline before calling it a failure.
  const auto deadline = MonotonicClock::now() + followd::core::from_seconds(deadline_s);
  while (cam.configure() != Status::kOk || cam.activate() != Status::kOk) {
    if (MonotonicClock::now() >= deadline) {
      std::fprintf(stderr, "followd-v4l2-probe: %s\n", cam.last_error().c_str());
      report["ok"] = false;
      return finish(2);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(p.retry_initial_ms));
  }
  const auto& f = cam.format();
  report["negotiated"] = {{"width", f.width_px},
                          {"height", f.height_px},
                          {"fps", f.fps},
                          {"buffers", f.buffers},
                          {"bytes_per_line", f.bytes_per_line}};
  std::printf("%s: %ux%u %s, %.2f fps, %u buffers\n", p.device.c_str(), f.width_px, f.height_px,
              p.pixel_format.c_str(), f.fps, f.buffers);

  std::vector<std::int64_t> stamps;
  std::vector<std::int64_t> ages_ns;  // dequeue time - kernel stamp: capture-to-userspace latency
  std::vector<std::uint64_t> seqs;
  bool sizes_ok = true;
  bool was_lost = false;
  while (static_cast<int>(stamps.size()) < frames && MonotonicClock::now() < deadline) {
    auto frame = cam.grab(std::chrono::milliseconds(200));
    if (cam.lost() != was_lost) {
      was_lost = cam.lost();
      std::printf("%s\n", cam.last_error().c_str());
    }
    if (!frame) continue;
    const auto now = MonotonicClock::now();
    stamps.push_back(to_ns(frame->stamp));
    ages_ns.push_back(to_ns(now) - to_ns(frame->stamp));
    seqs.push_back(frame->seq);
    sizes_ok = sizes_ok && frame->image.cols == static_cast<int>(f.width_px) &&
               frame->image.rows == static_cast<int>(f.height_px) && frame->image.type() == CV_8UC3;
    if (!quiet) {
      std::printf("frame %zu seq %llu stamp %lld ns age %.3f ms %dx%d\n", stamps.size(),
                  static_cast<unsigned long long>(frame->seq), static_cast<long long>(stamps.back()),
                  static_cast<double>(ages_ns.back()) / 1e6, frame->image.cols, frame->image.rows);
    }
  }
  bool increasing = true;
  for (std::size_t i = 1; i < stamps.size(); ++i) increasing = increasing && stamps[i] > stamps[i - 1];
  // Real cameras stamp start or end of exposure, both before the dequeue.
  // vivid stamps the nominal end-of-frame time, which can lie up to a frame
  // period after the dequeue: reported, and a failure only with --strict-stamps.
  std::int64_t max_ahead_ns = 0;
  for (auto a : ages_ns) max_ahead_ns = std::max(max_ahead_ns, -a);
  const bool not_future = max_ahead_ns == 0;
  const bool got_all = static_cast<int>(stamps.size()) >= frames;
  const bool ok = got_all && increasing && sizes_ok && cam.stats().non_monotonic_stamps == 0 &&
                  (not_future || !strict_stamps);
  report["captured"] = stamps.size();
  report["timestamps_ns"] = stamps;
  report["sequence"] = seqs;
  report["age_ns"] = ages_ns;
  report["stamps_increasing"] = increasing;
  report["stamps_not_in_future"] = not_future;
  report["max_stamp_ahead_ns"] = max_ahead_ns;
  report["sizes_match"] = sizes_ok;
  report["ok"] = ok;
  if (stamps.size() >= 2) {
    const double span_s = static_cast<double>(stamps.back() - stamps.front()) / 1e9;
    report["measured_fps"] = static_cast<double>(stamps.size() - 1) / span_s;
  }
  const auto& s = cam.stats();
  std::printf(
      "captured %zu/%d frames, dropped %llu, corrupt %llu, losses %llu, reconnects %llu, stamps %s%s, "
      "max stamp ahead of dequeue %.3f ms\n",
      stamps.size(), frames, static_cast<unsigned long long>(s.dropped),
      static_cast<unsigned long long>(s.corrupt), static_cast<unsigned long long>(s.losses),
      static_cast<unsigned long long>(s.reconnects), increasing ? "increasing" : "NOT increasing",
      s.non_monotonic_stamps ? " (driver clock not monotonic)" : "", static_cast<double>(max_ahead_ns) / 1e6);
  (void)cam.deactivate();
  return finish(ok ? 0 : 1);
}
