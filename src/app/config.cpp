// SPDX-License-Identifier: Apache-2.0
#include "app/config.hpp"
#include "core/geometry.hpp"

#include <fmt/format.h>

#include <numbers>
#include <numeric>

#include "hal/ultrasonic.hpp"

namespace followd::app {

void describe(core::FieldVisitor& f, Config& c) {
  f.table("camera", "camera calibration and mounting (shared by servo, simulator, HAL)",
          [&](core::FieldVisitor& s) {
            core::describe(s, c.camera);
            s.table("source", "where frames come from",
                    [&](core::FieldVisitor& t) { hal::describe(t, c.camera_source); });
          });
  f.table("robot", "differential-drive geometry (method.md 3.1)",
          [&](core::FieldVisitor& s) { core::describe(s, c.robot); });
  f.table("tracker", "KCF + TCB tracker (method.md 1)",
          [&](core::FieldVisitor& s) { track::describe(s, c.tracker); });
  f.table("redetect", "re-detection when the target is lost (method.md 2)",
          [&](core::FieldVisitor& s) { redetect::describe(s, c.redetect); });
  f.table("servo", "IBVS PI control, limits and safety (method.md 3)",
          [&](core::FieldVisitor& s) { servo::describe(s, c.servo); });
  f.table("guider", "follow state machine", [&](core::FieldVisitor& s) { guider::describe(s, c.guider); });
  f.table("drive", "motor controllers", [&](core::FieldVisitor& s) { hal::describe(s, c.drive); });
  f.table("range", "ultrasonic range sensors", [&](core::FieldVisitor& s) { hal::describe(s, c.range); });
  f.table("daemon", "the followd process: logging, control socket, real time",
          [&](core::FieldVisitor& s) { describe(s, c.daemon); });
  check_range_freshness(f, c);
}

void check_range_freshness(core::FieldVisitor& f, const Config& c) {
  // fl-range pings one sensor per cycle; the servo drops readings older than
  // range_fresh_s, so a layout whose readings age past that would leave the
  // obstacle stop blind to a sensor for part of every round.
  if (c.range.backend == "none") return;
  const hal::RangeTiming t = hal::range_timing(c.range, c.daemon.range_period_s());
  constexpr double kMs = 1e3;
  f.check(t.worst_age_s <= c.servo.range_fresh_s + 1e-9, "servo.range_fresh_s",
          fmt::format(
              "{} [[range.sensors]], one ping each per fl-range cycle of {:.1f} ms (the larger of 1 / "
              "rate_hz and 1 ms + range.no_echo_timeout_ms + range.inter_ping_gap_ms): a sensor's reading "
              "is replaced every {:.1f} ms and is {:.1f} ms old when its next ping ends, more than "
              "servo.range_fresh_s {:.1f} ms; use fewer sensors, a shorter no_echo_timeout_ms or "
              "inter_ping_gap_ms, a higher fl-range rate_hz, or a larger range_fresh_s",
              c.range.sensors.size(), kMs * t.slot_s, kMs * t.refresh_s, kMs * t.worst_age_s,
              kMs * c.servo.range_fresh_s));
}

servo::ServoParams servo_params(const Config& c) {
  servo::ServoParams s = c.servo;
  if (const ThreadTableEntry* row = c.daemon.thread("fl-servo"); row != nullptr && row->rate_hz > 0.0)
    s.rate_hz = row->rate_hz;
  s.search_timeout_s = c.guider.search_timeout_s;
  if (c.range.backend != "none") {
    const hal::RangeTiming t = hal::range_timing(c.range, c.daemon.range_period_s());
    s.range_median_lag_s = 0.5 * (c.range.median_samples - 1) * t.refresh_s;
  }
  s.range_mounts.clear();
  for (const hal::UltrasonicSensorParams& u : c.range.sensors) {
    s.range_mounts.push_back(
        {u.forward_m, u.left_m, core::deg_to_rad(u.yaw_deg), core::deg_to_rad(0.5 * u.cone_deg)});
  }
  return s;
}

static std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) {
    if (!out.empty()) out += '\n';
    out += l;
  }
  return out;
}

ConfigError::ConfigError(std::vector<std::string> problems)
    : std::runtime_error(join_lines(problems)), problems_(std::move(problems)) {}

}  // namespace followd::app
