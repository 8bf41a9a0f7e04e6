// SPDX-License-Identifier: Apache-2.0
// `followd run`: the service. Devices up, pipeline threads, control socket,
// systemd notification and watchdog; SIGTERM/SIGINT: zero, wait, deactivate.
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <chrono>

#include <spdlog/spdlog.h>

#include "app/commands.hpp"
#include "app/control.hpp"
#include "app/guider_stack.hpp"
#include "app/hardware.hpp"
#include "app/notify.hpp"
#include "app/pipeline.hpp"
#include "app/realtime.hpp"
#include "hal/clock.hpp"

namespace followd::app {
namespace {

/// Blocks SIGTERM/SIGINT for every thread started after this (the pipeline's
/// threads inherit the mask) and returns a signalfd that reports them.
int block_termination_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) throw std::runtime_error("pthread_sigmask failed");
  const int fd = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
  if (fd < 0) throw std::runtime_error("signalfd failed");
  return fd;
}

std::string describe_command(const guider::Command& c) {
  switch (c.kind) {
    case guider::CommandKind::kStart:
      return c.has_box
                 ? fmt::format("start box [{}, {}, {}, {}]", c.box.x_px, c.box.y_px, c.box.w_px, c.box.h_px)
                 : std::string("start (acquire)");
    case guider::CommandKind::kStop:
      return "stop";
    case guider::CommandKind::kClearEstop:
      return "clear-estop";
  }
  return "?";
}

/// Samples the counters once per status interval to turn them into rates.
class RateMeter {
 public:
  void sample(const PipelineStatus& s, core::Timestamp now) {
    if (have_) {
      const double dt = core::to_seconds(now - at_);
      if (dt > 0) {
        rates_.frames_hz = static_cast<double>(s.frames_processed - frames_) / dt;
        rates_.servo_hz = static_cast<double>(s.servo_cycles - servo_) / dt;
        rates_.range_hz = static_cast<double>(s.range_readings - range_) / dt;
      }
    }
    have_ = true;
    at_ = now;
    frames_ = s.frames_processed;
    servo_ = s.servo_cycles;
    range_ = s.range_readings;
  }
  [[nodiscard]] const Rates& rates() const { return rates_; }

 private:
  bool have_ = false;
  core::Timestamp at_{};
  std::uint64_t frames_ = 0, servo_ = 0, range_ = 0;
  Rates rates_{};
};

std::string status_line(const PipelineStatus& s, const Rates& r) {
  const guider::State st = s.have_vision ? s.vision.state : guider::State::kIdle;
  return fmt::format("{} | {:.1f} fps, servo {:.0f} Hz, latency p99 {:.1f} ms{}{}", guider::to_string(st),
                     r.frames_hz, r.servo_hz, s.latency_p99_ms,
                     s.servo.stop_reason != nullptr ? " | stop: " : "",
                     s.servo.stop_reason != nullptr ? s.servo.stop_reason : "");
}

int run_daemon(const GlobalOptions& g) {
  const Config cfg = load_effective_config(g);
  const DaemonParams& d = cfg.daemon;
  Notifier notifier;
  const int sig_fd = block_termination_signals();

  // Configuration and sockets first: nothing can fail after the motors are up
  // except the hardware itself.
  ControlServer server(d.control_socket);
  hal::MonotonicSystemClock clock;
  Hardware hw = make_hardware(cfg, clock);
  GuiderStack guider(cfg, {*hw.camera, *hw.drive, hw.range.get(), clock});
  Pipeline& pipeline = guider.pipeline();

  RealtimeGrants realtime;
  if (d.lock_memory) realtime.add(core::lock_all_memory());
  std::string error;
  if (!pipeline.bring_up(error)) {
    spdlog::error("start-up failed: {}", error);
    return 1;
  }
  spdlog::info("devices up: camera {}, drive {}, range {}", cfg.camera_source.backend, cfg.drive.backend,
               cfg.range.backend);
  std::vector<core::RtReport> reports;
  pipeline.start_threads(d.threads, /*realtime=*/true, reports);
  for (const auto& r : reports) realtime.add(r);
  // The devices' own threads (started by configure() in bring_up) count the same.
  const hal::Lifecycle* devices[] = {hw.camera.get(), hw.drive.get(), hw.range.get()};
  for (const hal::Lifecycle* dev : devices)
    if (dev != nullptr)
      for (const auto& r : dev->thread_reports()) realtime.add(r);
  if (!realtime.may_start(d.require_realtime)) {
    const ShutdownReport s = pipeline.shut_down();
    spdlog::info("shutdown: {}", s.summary);
    return 1;
  }

  RateMeter meter;
  meter.sample(pipeline.status(), clock.now());
  notifier.ready(status_line(pipeline.status(), meter.rates()));
  spdlog::info("ready: control socket {}, watchdog {}", d.control_socket,
               notifier.watchdog_interval().count() > 0
                   ? fmt::format("{} ms", notifier.watchdog_interval().count() / 1000)
                   : std::string("off"));

  const auto handle = [&](const Request& req) -> nlohmann::json {
    if (req.kind == Request::Kind::kStatus) return status_json(pipeline.status(), meter.rates());
    if (guider::Refusal r = pipeline.command(req.command)) {
      spdlog::warn("control: {} refused: {}", describe_command(req.command), r);
      return {{"ok", false}, {"error", r}};
    }
    spdlog::info("control: {} accepted", describe_command(req.command));
    return {{"ok", true}};
  };

  const core::Duration heartbeat_max = std::chrono::milliseconds(d.heartbeat_timeout_ms);
  const core::Duration ping_every =
      notifier.watchdog_interval().count() > 0
          ? std::chrono::duration_cast<core::Duration>(notifier.watchdog_interval() / 2)
          : core::Duration::max();
  const core::Duration status_every = core::from_seconds(d.status_interval_s);
  core::Timestamp next_ping = clock.now();
  core::Timestamp next_status = clock.now() + status_every;
  std::string stale_reported;
  int exit_signal = 0;
  while (exit_signal == 0) {
    if (server.poll_once(50, handle, sig_fd)) {
      signalfd_siginfo info{};
      if (::read(sig_fd, &info, sizeof info) == static_cast<ssize_t>(sizeof info))
        exit_signal = static_cast<int>(info.ssi_signo);
    }
    guider::Transition t;
    while (pipeline.pop_transition(t))
      spdlog::info("state {} -> {} (frame {}): {}", guider::to_string(t.from), guider::to_string(t.to),
                   t.frame_seq, t.reason);
    FrameRecord rec;
    while (pipeline.pop_record(rec)) {
    }  // per-frame records are for replay; the service keeps only counters
    const core::Timestamp now = clock.now();
    if (now >= next_ping) {
      next_ping = now + (ping_every == core::Duration::max() ? std::chrono::seconds(1) : ping_every);
      const std::string stale = pipeline.stale_thread(now, heartbeat_max);
      if (stale.empty()) {
        notifier.watchdog();
        if (!stale_reported.empty()) spdlog::info("all heartbeats fresh again");
      } else if (stale != stale_reported) {
        spdlog::error("{} has not beaten for {} ms: withholding the watchdog ping", stale,
                      d.heartbeat_timeout_ms);
      }
      stale_reported = stale;
    }
    if (now >= next_status) {
      next_status = now + status_every;
      const PipelineStatus s = pipeline.status();
      meter.sample(s, now);
      notifier.status(status_line(s, meter.rates()));
    }
  }

  spdlog::info("{} received: stopping", exit_signal == SIGINT ? "SIGINT" : "SIGTERM");
  notifier.stopping("stopping: commanding zero");
  const ShutdownReport s = pipeline.shut_down();
  (s.drives_confirmed ? spdlog::info("shutdown: {}; devices deactivated", s.summary)
                      : spdlog::warn("shutdown: {}; devices deactivated", s.summary));
  guider::Transition t;
  while (pipeline.pop_transition(t))
    spdlog::info("state {} -> {} (frame {}): {}", guider::to_string(t.from), guider::to_string(t.to),
                 t.frame_seq, t.reason);
  ::close(sig_fd);
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, const GlobalOptions& g, CommandRunner& run) {
  CLI::App* sub = app.add_subcommand("run", "run the guider as a service (systemd Type=notify)");
  sub->fallthrough();  // `followd run --config F` as well as `followd --config F run`
  sub->callback([&g, &run] { run = [&g] { return run_daemon(g); }; });
}

}  // namespace followd::app
