// SPDX-License-Identifier: Apache-2.0
#include "hal/linux/gpio_ultrasonic.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace followd::hal::gpio {

namespace {

constexpr const char* kConsumer = "followd-range";
constexpr auto kTriggerPulse = std::chrono::microseconds(10);  // HC-SR04 datasheet minimum
// The sensor raises ECHO about 0.5 ms after TRIG (8 bursts of 40 kHz first);
// and its no-echo pulse may overrun 38 ms slightly: allow this much on top.
constexpr auto kEdgeMargin = std::chrono::milliseconds(5);

timespec to_timespec(core::Duration d) {
  const auto ns = std::max<std::int64_t>(0, d.count());
  return {static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

core::Timestamp from_timespec(const timespec& ts) {
  return core::from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

void sleep_until(core::Timestamp t) {
  const timespec ts = to_timespec(t.time_since_epoch());
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

class LibgpiodLines final : public UltrasonicLines {
 public:
  ~LibgpiodLines() override { close(); }

  bool open(const std::vector<UltrasonicSensorParams>& sensors, std::string& error) override {
    close();
    for (const auto& sp : sensors) {
      Lines s;
      const std::string where = "range sensor '" + sp.name + "' (" + sp.chip + " lines " +
                                std::to_string(sp.trigger_line) + "/" + std::to_string(sp.echo_line) + "): ";
      s.chip = gpiod_chip_open_lookup(sp.chip.c_str());
      if (s.chip == nullptr) {
        error = where + "cannot open the chip: " + std::strerror(errno);
        close();
        return false;
      }
      s.trigger = gpiod_chip_get_line(s.chip, static_cast<unsigned>(sp.trigger_line));
      s.echo = gpiod_chip_get_line(s.chip, static_cast<unsigned>(sp.echo_line));
      const bool ok = s.trigger != nullptr && s.echo != nullptr &&
                      gpiod_line_request_output(s.trigger, kConsumer, 0) == 0 &&
                      gpiod_line_request_both_edges_events(s.echo, kConsumer) == 0;
      const int err = errno;
      lines_.push_back(s);
      if (!ok) {
        error = where + "cannot request the lines (busy or out of range?): " + std::strerror(err);
        close();
        return false;
      }
    }
    return true;
  }

  void close() noexcept override {
    for (auto& s : lines_) {
      if (s.trigger != nullptr) {
        (void)gpiod_line_set_value(s.trigger, 0);
        gpiod_line_release(s.trigger);
      }
      if (s.echo != nullptr) gpiod_line_release(s.echo);
      if (s.chip != nullptr) gpiod_chip_close(s.chip);
    }
    lines_.clear();
  }

  void idle() noexcept override {
    for (auto& s : lines_) (void)gpiod_line_set_value(s.trigger, 0);
  }

  Status fire(std::size_t sensor, const RangeParams& p, core::Timestamp& trigger, Ping& ping) override {
    if (sensor >= lines_.size()) return Status::kInvalid;
    Lines& s = lines_[sensor];
    const auto timeout = std::chrono::milliseconds(p.no_echo_timeout_ms);
    // Drop edges left from earlier pings so they are not taken for this one.
    gpiod_line_event ev{};
    const timespec zero{0, 0};
    while (gpiod_line_event_wait(s.echo, &zero) == 1) {
      if (gpiod_line_event_read(s.echo, &ev) != 0) break;
    }
    if (gpiod_line_set_value(s.trigger, 1) != 0) return Status::kBusError;
    trigger = core::MonotonicClock::now();
    sleep_until(trigger + kTriggerPulse);
    if (gpiod_line_set_value(s.trigger, 0) != 0) return Status::kBusError;
    EchoEdges edges(trigger);
    // Deadline for the whole ping: the first edge comes within a time-out of
    // the trigger, the second within a time-out of the first.
    core::Timestamp deadline = trigger + timeout + kEdgeMargin;
    while (!edges.complete()) {
      const core::Timestamp now = core::MonotonicClock::now();
      if (now >= deadline) break;
      const timespec wait = to_timespec(deadline - now);
      const int rc = gpiod_line_event_wait(s.echo, &wait);
      if (rc < 0) return Status::kBusError;
      if (rc == 0) break;
      if (gpiod_line_event_read(s.echo, &ev) != 0) return Status::kBusError;
      const bool had_rise = edges.rose();
      edges.on_edge(ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE, from_timespec(ev.ts));
      if (!had_rise && edges.rose()) deadline = core::MonotonicClock::now() + timeout + kEdgeMargin;
    }
    ping = edges.classify(p);
    return Status::kOk;
  }

 private:
  struct Lines {
    gpiod_chip* chip = nullptr;
    gpiod_line* trigger = nullptr;
    gpiod_line* echo = nullptr;
  };
  std::vector<Lines> lines_;
};

}  // namespace

std::unique_ptr<UltrasonicLines> make_libgpiod_lines() { return std::make_unique<LibgpiodLines>(); }

GpioUltrasonic::GpioUltrasonic(const RangeParams& p)
    : params_(p), clock_(system_clock_), lines_(make_libgpiod_lines()) {}

GpioUltrasonic::GpioUltrasonic(const RangeParams& p, std::unique_ptr<UltrasonicLines> lines, Clock& clock)
    : params_(p), clock_(clock), lines_(std::move(lines)) {}

GpioUltrasonic::~GpioUltrasonic() {
  if (lines_) lines_->close();
}

Status GpioUltrasonic::configure() {
  lines_->close();
  configured_ = active_ = false;
  error_.clear();
  if (!lines_->open(params_.sensors, error_)) return Status::kUnavailable;
  windows_.assign(params_.sensors.size(), PingWindow(static_cast<std::size_t>(params_.median_samples)));
  configured_ = true;
  return Status::kOk;
}

Status GpioUltrasonic::activate() {
  if (!configured_) return Status::kNotActive;
  for (PingWindow& w : windows_) w.clear();  // a reading after a pause starts afresh
  active_ = true;
  return Status::kOk;
}

Status GpioUltrasonic::deactivate() {
  active_ = false;
  lines_->idle();
  return Status::kOk;
}

Status GpioUltrasonic::measure(std::size_t index, core::RangeReading& out) {
  if (!active_) return Status::kNotActive;
  if (index >= windows_.size()) return Status::kInvalid;
  out.sensor = static_cast<std::uint8_t>(index);
  clock_.sleep_until(quiet_until_);
  core::Timestamp trigger{};
  Ping ping;
  const Status s = lines_->fire(index, params_, trigger, ping);
  // Echoes of this ping must die out before any sensor fires again: after
  // its end, and after its whole no-echo time-out (a near echo ends the
  // pulse early while the burst still returns from farther away).
  const auto gap = std::chrono::milliseconds(params_.inter_ping_gap_ms);
  quiet_until_ =
      std::max(clock_.now(), trigger + std::chrono::milliseconds(params_.no_echo_timeout_ms)) + gap;
  out.stamp = trigger;
  if (s != Status::kOk) {
    out.valid = false;
    return s;
  }
  windows_[index].push(ping);
  return windows_[index].combine(out);
}

}  // namespace followd::hal::gpio
