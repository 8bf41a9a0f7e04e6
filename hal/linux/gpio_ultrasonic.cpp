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

}  // namespace

GpioUltrasonic::GpioUltrasonic(const RangeParams& p) : params_(p) {}

GpioUltrasonic::~GpioUltrasonic() { release(); }

void GpioUltrasonic::release() {
  for (auto& s : sensors_) {
    if (s.trigger != nullptr) {
      (void)gpiod_line_set_value(s.trigger, 0);
      gpiod_line_release(s.trigger);
    }
    if (s.echo != nullptr) gpiod_line_release(s.echo);
    if (s.chip != nullptr) gpiod_chip_close(s.chip);
  }
  sensors_.clear();
  configured_ = active_ = false;
}

Status GpioUltrasonic::configure() {
  release();
  error_.clear();
  for (const auto& sp : params_.sensors) {
    Sensor s;
    s.params = sp;
    const std::string where = "range sensor '" + sp.name + "' (" + sp.chip + " lines " +
                              std::to_string(sp.trigger_line) + "/" + std::to_string(sp.echo_line) + "): ";
    s.chip = gpiod_chip_open_lookup(sp.chip.c_str());
    if (s.chip == nullptr) {
      error_ = where + "cannot open the chip: " + std::strerror(errno);
      release();
      return Status::kUnavailable;
    }
    s.trigger = gpiod_chip_get_line(s.chip, static_cast<unsigned>(sp.trigger_line));
    s.echo = gpiod_chip_get_line(s.chip, static_cast<unsigned>(sp.echo_line));
    const bool ok = s.trigger != nullptr && s.echo != nullptr &&
                    gpiod_line_request_output(s.trigger, kConsumer, 0) == 0 &&
                    gpiod_line_request_both_edges_events(s.echo, kConsumer) == 0;
    const int err = errno;
    sensors_.push_back(s);
    if (!ok) {
      error_ = where + "cannot request the lines (busy or out of range?): " + std::strerror(err);
      release();
      return Status::kUnavailable;
    }
  }
  const auto n = static_cast<std::size_t>(params_.median_samples);
  pings_.assign(n, Ping{});
  scratch_.assign(n, 0.0);
  configured_ = true;
  return Status::kOk;
}

Status GpioUltrasonic::activate() {
  if (!configured_) return Status::kNotActive;
  active_ = true;
  return Status::kOk;
}

Status GpioUltrasonic::deactivate() {
  active_ = false;
  for (auto& s : sensors_) (void)gpiod_line_set_value(s.trigger, 0);
  return Status::kOk;
}

Ping GpioUltrasonic::ping(Sensor& s, core::Timestamp& trigger_time, bool& gpio_error) {
  const auto timeout = std::chrono::milliseconds(params_.no_echo_timeout_ms);
  sleep_until(quiet_until_);
  // Drop edges left from earlier pings so they are not taken for this one.
  gpiod_line_event ev{};
  const timespec zero{0, 0};
  while (gpiod_line_event_wait(s.echo, &zero) == 1) {
    if (gpiod_line_event_read(s.echo, &ev) != 0) break;
  }
  if (gpiod_line_set_value(s.trigger, 1) != 0) {
    gpio_error = true;
    return {};
  }
  trigger_time = core::MonotonicClock::now();
  sleep_until(trigger_time + kTriggerPulse);
  if (gpiod_line_set_value(s.trigger, 0) != 0) {
    gpio_error = true;
    return {};
  }
  EchoEdges edges(trigger_time);
  // Deadline for the whole ping: the first edge comes within a time-out of
  // the trigger, the second within a time-out of the first.
  core::Timestamp deadline = trigger_time + timeout + kEdgeMargin;
  while (!edges.complete()) {
    const core::Timestamp now = core::MonotonicClock::now();
    if (now >= deadline) break;
    const timespec wait = to_timespec(deadline - now);
    const int rc = gpiod_line_event_wait(s.echo, &wait);
    if (rc < 0) {
      gpio_error = true;
      break;
    }
    if (rc == 0) break;
    if (gpiod_line_event_read(s.echo, &ev) != 0) {
      gpio_error = true;
      break;
    }
    const bool had_rise = edges.rose();
    edges.on_edge(ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE, from_timespec(ev.ts));
    if (!had_rise && edges.rose()) deadline = core::MonotonicClock::now() + timeout + kEdgeMargin;
  }
  quiet_until_ = core::MonotonicClock::now() + std::chrono::milliseconds(params_.inter_ping_gap_ms);
  return edges.classify(params_);
}

Status GpioUltrasonic::measure(std::size_t index, core::RangeReading& out) {
  if (!active_) return Status::kNotActive;
  if (index >= sensors_.size()) return Status::kInvalid;
  out.sensor = static_cast<std::uint8_t>(index);
  bool gpio_error = false;
  core::Timestamp trigger_time{};
  for (auto& p : pings_) {
    p = ping(sensors_[index], trigger_time, gpio_error);
    if (gpio_error) break;
  }
  out.stamp = trigger_time;
  if (gpio_error) {
    out.valid = false;
    return Status::kBusError;
  }
  return combine_pings(pings_, scratch_, out);
}

}  // namespace followd::hal::gpio
