// SPDX-License-Identifier: Apache-2.0
#include "app/bench/bench_runner.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <spdlog/spdlog.h>

#include "core/periodic.hpp"
#include "hal/clock.hpp"

namespace followd::app::bench {

namespace {

using nlohmann::json;
using std::chrono::milliseconds;
using Clock = core::MonotonicClock;

// Conditions are polled this often (the resolution of the measured stop and
// detection times); commands go out at the servo period only.
constexpr auto kPollPeriod = milliseconds(2);
constexpr double kStoppedRadS = 0.05;  // |wheel speed| below this is "stopped"
constexpr double kMovedRadS = 0.02;    // first visible reaction to a step

double ms(core::Duration d) { return core::to_seconds(d) * 1e3; }

/// One segment of the motion profile: the command ramps linearly from the
/// previous segment's end to `left/right` over `ramp_s`, then holds.
struct Segment {
  const char* name;
  double left_rad_s;
  double right_rad_s;
  double ramp_s;
  double hold_s;
};

struct Sample {
  double t_s;
  core::WheelCommand cmd;
  bool have_fb;
  core::WheelCommand fb;
  core::Timestamp fb_stamp;
};

class Runner {
 public:
  Runner(BenchTarget& t, core::Duration command_period) : t_(t), command_period_(command_period) {}

  json run() {
    json scenarios = json::array();
    bool all = true;
    auto add = [&](json s) {
      all = all && s.value("pass", false);
      spdlog::info("bench: {:<15} {}  {}", s["name"].get<std::string>(),
                   s["pass"].get<bool>() ? "PASS" : "FAIL", s.value("detail", std::string{}));
      scenarios.push_back(std::move(s));
    };
    json up = bring_up();
    const bool up_ok = up["pass"].get<bool>();
    add(std::move(up));
    json profile = json::object();
    if (up_ok) {
      profile = motion_profile();
      add(profile["scenario"]);
      add(fault_scenario(
          "drive_fault", [&] { return t_.inject_drive_fault(); }, [] { return Hook{}; }, true));
      add(bus_silence());
      add(master_stopped());
      add(final_stop());
    }
    stop_motors();
    return json{{"backend", t_.backend()},
                {"pass", all},
                {"command_period_ms", ms(command_period_)},
                {"scenarios", scenarios},
                {"profile", profile.value("figures", json::object())}};
  }

 private:
  void stop_motors() {
    (void)t_.drive().command({0.0, 0.0});
    (void)t_.drive().deactivate();
  }

  /// Commands `cmd` for `d` at the servo period, calling `each`.
  void hold(core::WheelCommand cmd, core::Duration d, const std::function<void()>& each = {}) {
    hal::MonotonicSystemClock clock;
    const auto end = clock.now() + d;
    core::PeriodicSchedule commands(command_period_, clock.now());
    while (clock.now() < end) {
      (void)t_.drive().command(cmd);
      if (each) each();
      clock.sleep_until(commands.deadline());
      (void)commands.wake(clock.now());
    }
  }

  /// Waits until `pred` or `limit`, commanding `cmd` at the servo period (as
  /// the daemon would: a faster loop only floods the bus) and checking `pred`
  /// every kPollPeriod; returns the time taken.
  std::optional<core::Duration> until(core::WheelCommand cmd, core::Duration limit,
                                      const std::function<bool()>& pred) {
    hal::MonotonicSystemClock clock;
    const auto start = clock.now();
    core::PeriodicSchedule commands(command_period_, start);
    (void)t_.drive().command(cmd);
    while (clock.now() - start < limit) {
      if (pred()) return clock.now() - start;
      clock.sleep_until(std::min(commands.deadline(), clock.now() + kPollPeriod));
      if (clock.now() >= commands.deadline()) {
        (void)commands.wake(clock.now());
        (void)t_.drive().command(cmd);
      }
    }
    return std::nullopt;
  }

  bool stopped() {
    const auto v = t_.wheel_speeds();
    return v && std::abs(v->left_rad_s) < kStoppedRadS && std::abs(v->right_rad_s) < kStoppedRadS;
  }

  /// Asks the feedback only: probing with a command here would send zero
  /// velocity between the scenario's own commands and stop the wheels for
  /// the master (a kernel run showed exactly that: "stopped" before any
  /// fault reaction had happened).
  bool master_reports_fault() {
    hal::DriveFeedback fb;
    const hal::Status s = t_.drive().feedback(fb);
    return s == hal::Status::kDeviceFault || s == hal::Status::kTimeout || s == hal::Status::kBusError;
  }

  json bring_up() {
    const auto t0 = Clock::now();
    json s{{"name", "bring_up"}};
    if (const hal::Status c = t_.drive().configure(); c != hal::Status::kOk) {
      s["pass"] = false;
      s["detail"] = "configure: " + std::string(hal::to_string(c)) + ": " + t_.last_error();
      return s;
    }
    const auto t1 = Clock::now();
    if (const hal::Status a = t_.drive().activate(); a != hal::Status::kOk) {
      s["pass"] = false;
      s["detail"] = "activate: " + std::string(hal::to_string(a)) + ": " + t_.last_error();
      return s;
    }
    s["pass"] = true;
    s["configure_ms"] = ms(t1 - t0);
    s["activate_ms"] = ms(Clock::now() - t1);
    s["detail"] = "configured and enabled";
    return s;
  }

  json motion_profile() {
    const Segment profile[] = {
        {"ramp_up", 4.0, 4.0, 1.0, 1.0}, {"reversal", -3.0, -3.0, 0.0, 1.5}, {"step", 2.0, 2.0, 0.0, 1.0},
        {"turn", 1.0, 3.0, 0.0, 1.0},    {"stop", 0.0, 0.0, 0.0, 1.0},
    };
    std::vector<Sample> samples;
    samples.reserve(8000);
    hal::MonotonicSystemClock clock;
    const auto start = clock.now();
    core::PeriodicSchedule commands(command_period_, start);
    core::WheelCommand from{0.0, 0.0};
    json segments = json::array();
    std::vector<double> latencies_ms;
    double sq_sum = 0.0;
    std::size_t sq_n = 0;
    bool pass = true;
    for (const Segment& seg : profile) {
      const auto seg_start = clock.now();
      const core::WheelCommand to{seg.left_rad_s, seg.right_rad_s};
      const std::size_t first = samples.size();
      const double dur = seg.ramp_s + seg.hold_s;
      std::optional<double> latency;
      double pre_left = 0.0;
      bool have_pre = false;
      for (double ts = 0.0; ts < dur; ts = core::to_seconds(clock.now() - seg_start)) {
        const double a = seg.ramp_s > 0.0 ? std::min(1.0, ts / seg.ramp_s) : 1.0;
        const core::WheelCommand cmd{from.left_rad_s + a * (to.left_rad_s - from.left_rad_s),
                                     from.right_rad_s + a * (to.right_rad_s - from.right_rad_s)};
        const auto sent = clock.now();
        (void)t_.drive().command(cmd);
        hal::DriveFeedback fb;
        const bool ok = t_.drive().feedback(fb) == hal::Status::kOk;
        samples.push_back({core::to_seconds(sent - start),
                           cmd,
                           ok,
                           {fb.left.velocity_rad_s, fb.right.velocity_rad_s},
                           fb.stamp});
        if (ok && !have_pre) {
          pre_left = fb.left.velocity_rad_s;
          have_pre = true;
        }
        // Latency (steps only): from the first command of a step to the first
        // feedback sampled after it that shows the wheel reacting.
        if (ok && !latency && seg.ramp_s == 0.0 && to.left_rad_s != from.left_rad_s && fb.stamp > seg_start &&
            std::abs(fb.left.velocity_rad_s - pre_left) > kMovedRadS)
          latency = ms(fb.stamp - seg_start);
        if (ok) {
          sq_sum += std::pow(cmd.left_rad_s - fb.left.velocity_rad_s, 2) +
                    std::pow(cmd.right_rad_s - fb.right.velocity_rad_s, 2);
          sq_n += 2;
        }
        clock.sleep_until(commands.deadline());
        (void)commands.wake(clock.now());
      }
      // Steady state: the last 30 % of the hold, where the ramp is over.
      const double settle_from = seg.ramp_s + 0.7 * seg.hold_s;
      double err_sum = 0.0;
      std::size_t n = 0;
      for (std::size_t i = first; i < samples.size(); ++i) {
        const Sample& s = samples[i];
        if (!s.have_fb || s.t_s - samples[first].t_s < settle_from) continue;
        err_sum +=
            std::abs(s.cmd.left_rad_s - s.fb.left_rad_s) + std::abs(s.cmd.right_rad_s - s.fb.right_rad_s);
        n += 2;
      }
      const double steady_err = n > 0 ? err_sum / static_cast<double>(n) : INFINITY;
      const double limit = 0.02 * std::max(std::abs(to.left_rad_s), std::abs(to.right_rad_s)) + 0.05;
      const bool seg_pass = n > 0 && steady_err <= limit;
      pass = pass && seg_pass;
      json js{{"name", seg.name},
              {"left_rad_s", to.left_rad_s},
              {"right_rad_s", to.right_rad_s},
              {"steady_state_error_rad_s", n > 0 ? json(steady_err) : json(nullptr)},
              {"limit_rad_s", limit},
              {"pass", seg_pass}};
      if (latency) {
        js["latency_ms"] = *latency;
        latencies_ms.push_back(*latency);
      }
      segments.push_back(js);
      from = to;
    }
    const double rms = sq_n > 0 ? std::sqrt(sq_sum / static_cast<double>(sq_n)) : INFINITY;
    std::sort(latencies_ms.begin(), latencies_ms.end());
    json figures{
        {"segments", segments},
        {"samples", samples.size()},
        {"tracking_rms_rad_s", rms},
        {"latency_ms",
         {{"count", latencies_ms.size()},
          {"median", latencies_ms.empty() ? json(nullptr) : json(latencies_ms[latencies_ms.size() / 2])},
          {"max", latencies_ms.empty() ? json(nullptr) : json(latencies_ms.back())}}}};
    char detail[160];
    std::snprintf(detail, sizeof detail,
                  "tracking RMS %.3f rad/s, latency median %.1f ms max %.1f ms (%zu steps)", rms,
                  latencies_ms.empty() ? NAN : latencies_ms[latencies_ms.size() / 2],
                  latencies_ms.empty() ? NAN : latencies_ms.back(), latencies_ms.size());
    std::string text = detail;
    if (!pass) {
      text += " (" + t_.last_error() + ")";
      stop_motors();
    }
    return json{{"scenario", {{"name", "motion_profile"}, {"pass", pass}, {"detail", text}}},
                {"figures", figures}};
  }

  /// Recovers after a fault scenario: restores the hook, clears, re-enables.
  bool recover(const std::function<Hook()>& restore, std::string& detail) {
    (void)restore();
    hal::MonotonicSystemClock clock;
    clock.sleep_until(clock.now() + milliseconds(300));  // let heartbeats and feedback resume
    if (t_.drive().clear_faults() != hal::Status::kOk || t_.drive().activate() != hal::Status::kOk) {
      detail += "; recovery failed: " + t_.last_error();
      return false;
    }
    detail += "; recovered (clear_faults + activate)";
    return true;
  }

  /// Runs at `speed`, applies `inject`, then checks the master reports the
  /// fault (when `master_must_see`) and the wheels stop within the bounds.
  json fault_scenario(const char* name, const std::function<Hook()>& inject,
                      const std::function<Hook()>& restore, bool master_must_see) {
    constexpr double speed = 3.0;
    json s{{"name", name}};
    const auto spun = until({speed, speed}, milliseconds(3000), [&] {
      const auto v = t_.wheel_speeds();
      return v && std::abs(v->left_rad_s - speed) < 0.1 && std::abs(v->right_rad_s - speed) < 0.1;
    });
    if (!spun) {
      s["pass"] = false;
      s["detail"] = "wheels did not reach " + std::to_string(speed) + " rad/s before the injection";
      stop_motors();
      return s;
    }
    const auto injected_at = Clock::now();
    const Hook h = inject();
    if (!h.supported) {
      s["pass"] = true;
      s["skipped"] = true;
      s["detail"] = "skipped: " + h.why;
      hold({0.0, 0.0}, milliseconds(500));
      return s;
    }
    if (!h.ok) {
      s["pass"] = false;
      s["detail"] = "injection failed: " + h.why;
      stop_motors();
      return s;
    }
    const auto stop_bound = t_.fault_stop_bound(speed);
    const auto detect_bound = t_.silence_detect_bound() + stop_bound;
    const auto detected = master_must_see
                              ? until({speed, speed}, detect_bound, [&] { return master_reports_fault(); })
                              : std::optional<core::Duration>{};
    // Both measured from the injection: detection, then the stop it causes.
    const auto stop_limit = stop_bound + detect_bound;
    const auto halted =
        until({speed, speed}, stop_limit - (Clock::now() - injected_at), [&] { return stopped(); });
    const auto stopped_after = Clock::now() - injected_at;
    bool pass = halted.has_value() && (!master_must_see || detected.has_value());
    s["master_detect_ms"] = detected ? json(ms(*detected)) : json(nullptr);
    s["stopped_ms"] = halted ? json(ms(stopped_after)) : json(nullptr);
    s["bound_ms"] = ms(stop_limit);
    std::string detail = std::string(detected          ? "master reported the fault"
                                     : master_must_see ? "master did NOT report"
                                                       : "") +
                         (halted ? ", wheels stopped" : ", wheels did NOT stop") + " (" + t_.last_error() +
                         ")";
    if (!halted) stop_motors();
    (void)restore();
    // The master's own word on it, once it hears the drives again: its
    // first feedback sampled after the restore must show the wheels stopped
    // (for bus silence this is the first thing the master can know at all).
    const auto confirmed = master_confirms_stop(t_.silence_detect_bound() + stop_bound);
    s["master_confirms_stop"] = confirmed;
    detail +=
        confirmed ? "; master's fresh feedback: stopped" : "; master's fresh feedback: NOT stopped or none";
    pass = recover([] { return Hook{}; }, detail) && pass && confirmed;
    s["pass"] = pass;
    s["detail"] = detail;
    return s;
  }

  /// True when, within `limit`, the master delivers a feedback sample
  /// stamped after now (whatever its status: a latched fault still fills
  /// it) with both wheels below kStoppedRadS. Not just the first such
  /// sample: the master's reading may trail the drive by a cycle or two
  /// (a Modbus run under load saw the simulator stopped, the master's next
  /// sample still a little above the threshold).
  bool master_confirms_stop(core::Duration limit) {
    hal::MonotonicSystemClock clock;
    const auto from = clock.now();
    while (clock.now() - from < limit) {
      hal::DriveFeedback fb;
      (void)t_.drive().feedback(fb);
      if (fb.stamp > from && std::abs(fb.left.velocity_rad_s) < kStoppedRadS &&
          std::abs(fb.right.velocity_rad_s) < kStoppedRadS)
        return true;
      clock.sleep_until(clock.now() + milliseconds(5));
    }
    return false;
  }

  json bus_silence() {
    json s = fault_scenario(
        "bus_silence", [&] { return t_.set_bus_silence(true); }, [&] { return t_.set_bus_silence(false); },
        true);
    return s;
  }

  json master_stopped() {
    constexpr double speed = 3.0;
    json s{{"name", "master_stopped"}, {"method", t_.master_stopped_method()}};
    const auto spun = until({speed, speed}, milliseconds(3000), [&] {
      const auto v = t_.wheel_speeds();
      return v && std::abs(v->left_rad_s - speed) < 0.1 && std::abs(v->right_rad_s - speed) < 0.1;
    });
    if (!spun) {
      s["pass"] = false;
      s["detail"] = "wheels did not reach speed before the injection";
      stop_motors();
      return s;
    }
    const Hook h = t_.set_master_stopped(true);
    if (!h.supported) {
      s["pass"] = true;
      s["skipped"] = true;
      s["detail"] = "skipped: " + h.why;
      return s;
    }
    // From here the master sends nothing: only the drives' own supervision can stop them.
    const auto bound = t_.master_loss_stop_bound(speed);
    const auto halted = until({speed, speed}, bound + milliseconds(2000), [&] { return stopped(); });
    const bool in_time = halted && *halted <= bound;
    s["stopped_ms"] = halted ? json(ms(*halted)) : json(nullptr);
    s["bound_ms"] = ms(bound);
    std::string detail = halted ? (in_time ? "drives stopped on their own within the bound"
                                           : "drives stopped on their own, but LATE")
                                : "drives did NOT stop on their own";
    (void)t_.set_master_stopped(false);
    if (!halted) stop_motors();
    const bool rec = recover([&] { return Hook{}; }, detail);
    s["pass"] = in_time && rec;
    s["detail"] = detail;
    return s;
  }

  json final_stop() {
    json s{{"name", "final_stop"}};
    hold({2.0, 2.0}, milliseconds(500));
    const hal::Status d = t_.drive().deactivate();
    const bool refused = t_.drive().command({1.0, 1.0}) != hal::Status::kOk;
    const bool halted = until({0.0, 0.0}, t_.fault_stop_bound(2.0), [&] { return stopped(); }).has_value();
    s["pass"] = d == hal::Status::kOk && refused && halted;
    s["detail"] = std::string("deactivate ") + std::string(hal::to_string(d)) +
                  (refused ? ", commands refused" : ", commands still accepted") +
                  (halted ? ", wheels stopped" : ", wheels NOT stopped");
    return s;
  }

  BenchTarget& t_;
  core::Duration command_period_;  ///< the servo loop's period: how often a real daemon commands
};

}  // namespace

json run_bench(BenchTarget& target, core::Duration command_period) {
  return Runner(target, command_period).run();
}

}  // namespace followd::app::bench
