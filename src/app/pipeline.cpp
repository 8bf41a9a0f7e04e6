// SPDX-License-Identifier: Apache-2.0
#include "app/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>

#include <fmt/format.h>

namespace followd::app {
namespace {

constexpr std::array<std::string_view, 4> kThreadNames{"fl-capture", "fl-vision", "fl-servo", "fl-range"};
constexpr auto kGrabTimeout = std::chrono::milliseconds(100);

double ms(core::Duration d) { return core::to_seconds(d) * 1e3; }

std::string device_error(std::string_view what, std::string_view step, hal::Status s) {
  return fmt::format("{}: {} failed ({})", what, step, hal::to_string(s));
}

}  // namespace

Pipeline::Pipeline(const DaemonParams& params, PipelineDevices devices, guider::VisionWorker& vision,
                   guider::ServoStage& servo, core::Duration servo_period)
    : params_(params), dev_(devices), vision_(vision), servo_(servo), servo_period_(servo_period) {
  has_range_ = dev_.range != nullptr && dev_.range->sensor_count() > 0;
  range_period_ = core::from_seconds(params_.range_period_s());
  if (has_range_) {
    // Sensors not yet measured read "no echo, stamp 0" under their own index.
    range_set_.count =
        static_cast<std::uint8_t>(std::min(dev_.range->sensor_count(), range_set_.readings.size()));
    for (std::size_t i = 0; i < range_set_.count; ++i)
      range_set_.readings[i].sensor = static_cast<std::uint8_t>(i);
  }
}

bool Pipeline::bring_up(std::string& error) {
  // Order: sensors first, motors last, so a failure never leaves them energised.
  hal::Status s = hal::Status::kOk;
  if (has_range_) {
    if ((s = dev_.range->configure()) != hal::Status::kOk) {
      error = device_error("range sensors", "configure", s);
      return false;
    }
    if ((s = dev_.range->activate()) != hal::Status::kOk) {
      error = device_error("range sensors", "activate", s);
      (void)dev_.range->deactivate();
      return false;
    }
  }
  const auto undo_range = [&] {
    if (has_range_) (void)dev_.range->deactivate();
  };
  if ((s = dev_.camera.configure()) != hal::Status::kOk || (s = dev_.camera.activate()) != hal::Status::kOk) {
    const std::string detail = dev_.camera.last_error();
    error = device_error("camera", "start", s) + (detail.empty() ? "" : ": " + detail);
    (void)dev_.camera.deactivate();
    undo_range();
    return false;
  }
  if ((s = dev_.drive.configure()) != hal::Status::kOk || (s = dev_.drive.activate()) != hal::Status::kOk) {
    error = device_error("drive", "start", s);
    (void)dev_.drive.deactivate();
    (void)dev_.camera.deactivate();
    undo_range();
    return false;
  }
  return true;
}

// ------------------------------------------------------------ the stages --

void Pipeline::drain_commands() {
  guider::Command c;
  while (commands_.try_pop(c)) {
    if (vision_.command(c) != nullptr) counters_.commands_refused.fetch_add(1, std::memory_order_relaxed);
  }
}

void Pipeline::process_frame(hal::Frame& frame) {
  drain_commands();
  (void)to_vision_.read(vision_servo_report_);
  publish_vision(frame, vision_.process(frame, vision_servo_report_, dev_.clock.now()));
}

void Pipeline::publish_vision(const hal::Frame& frame, const guider::VisionOutput& out) {
  to_servo_.publish(out);
  vision_status_.publish(out);
  vision_latency_.record(out.processed - frame.stamp);
  if (out.search_ms > 0.0) search_time_.record(core::from_seconds(out.search_ms * 1e-3));
  if (observer_) observer_(frame, out);
  counters_.frames_processed.fetch_add(1, std::memory_order_relaxed);
}

void Pipeline::read_ranges() {
  // One ping of one sensor per cycle, the sensors in turn: every reading is
  // replaced each round (hal::range_timing); published after each ping so
  // the servo gets a reading as soon as its ping ended.
  const hal::Status s =
      range_rounds_.cycle(*dev_.range, dev_.clock, std::span(range_set_.readings.data(), range_set_.count));
  if (s == hal::Status::kOk) {
    counters_.range_readings.fetch_add(1, std::memory_order_relaxed);
  } else {
    counters_.range_errors.fetch_add(1, std::memory_order_relaxed);
  }
  ranges_.publish(range_set_);
}

guider::ServoOutput Pipeline::servo_tick(core::Timestamp now) {
  // Everything here is real-time: mailboxes, the drive's RT-safe calls, the
  // stage (no allocation), histogram increments, a non-blocking ring push.
  if (to_servo_.read(servo_vision_) != core::MailboxRead::kEmpty) servo_has_vision_ = true;
  (void)ranges_.read(servo_ranges_);
  guider::ServoInput in;
  in.now = now;
  in.vision = servo_has_vision_ ? &servo_vision_ : nullptr;
  in.ranges = {servo_ranges_.readings.data(), servo_ranges_.count};
  in.feedback_status = dev_.drive.feedback(in.feedback);
  in.last_command_status = last_command_status_;
  const guider::ServoOutput out = servo_.tick(in);
  last_command_status_ = dev_.drive.command(out.wheels);
  if (last_command_status_ != hal::Status::kOk ||
      (in.feedback_status != hal::Status::kOk && in.feedback_status != hal::Status::kNoData))
    counters_.drive_errors.fetch_add(1, std::memory_order_relaxed);
  to_vision_.publish(servo_.report());
  servo_status_.publish(out);
  if (out.new_measurement) {
    latency_.record(out.capture_to_command);
    (void)records_.push(FrameRecord{servo_vision_.measurement.capture_stamp, out.frame_seq,
                                    servo_vision_.state, servo_vision_.measurement, out.twist, out.wheels,
                                    out.stop_reason, now});
  }
  counters_.servo_cycles.fetch_add(1, std::memory_order_relaxed);
  return out;
}

// --------------------------------------------------------------- stepped --

/// One frame at a time on a helper thread: start() hands a frame over,
/// finish() waits for its output. Only the helper touches the vision worker
/// between the two.
class Pipeline::SteppedVision {
 public:
  explicit SteppedVision(guider::VisionWorker& vision) : vision_(vision), thread_([this] { loop(); }) {}
  SteppedVision(const SteppedVision&) = delete;
  SteppedVision& operator=(const SteppedVision&) = delete;
  ~SteppedVision() {
    {
      const std::lock_guard lock(m_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

  [[nodiscard]] bool busy() const noexcept { return busy_; }
  void start(hal::Frame&& frame, const guider::ServoReport& report, core::Timestamp now) {
    {
      const std::lock_guard lock(m_);
      frame_ = std::move(frame);
      report_ = report;
      now_ = now;
      job_ = true;
    }
    busy_ = true;
    cv_.notify_all();
  }
  /// Waits for the frame started last; returns it and its output.
  const guider::VisionOutput& finish(hal::Frame& frame) {
    std::unique_lock lock(m_);
    cv_.wait(lock, [this] { return !job_; });
    busy_ = false;
    frame = frame_;
    return out_;
  }

 private:
  void loop() {
    std::unique_lock lock(m_);
    for (;;) {
      cv_.wait(lock, [this] { return job_ || quit_; });
      if (quit_) return;
      lock.unlock();
      // frame_/report_/now_ are not written while job_ is set.
      guider::VisionOutput out = vision_.process(frame_, report_, now_);
      lock.lock();
      out_ = out;
      job_ = false;
      cv_.notify_all();
    }
  }

  guider::VisionWorker& vision_;
  std::mutex m_;
  std::condition_variable cv_;
  bool job_ = false, quit_ = false;
  bool busy_ = false;  ///< caller's side: started and not yet finished
  hal::Frame frame_;
  guider::ServoReport report_{};
  core::Timestamp now_{};
  guider::VisionOutput out_{};
  std::thread thread_;  // last: starts after the members it uses exist
};

Pipeline::~Pipeline() { stop_threads(); }

void Pipeline::set_pipelined_vision(bool on) {
  if (on && !stepped_) stepped_ = std::make_unique<SteppedVision>(vision_);
  if (!on) stepped_.reset();
}

StepResult Pipeline::step() {
  if (!step_schedule_) {
    step_schedule_.emplace(servo_period_, dev_.clock.now());
    next_range_ = dev_.clock.now();
  }
  dev_.clock.sleep_until(step_schedule_->deadline());
  const core::Timestamp now = dev_.clock.now();
  const core::Tick tick = step_schedule_->wake(now);
  jitter_.record(tick.lateness);
  StepResult r;
  if (has_range_ && now >= next_range_) {
    const std::size_t reads = one_sensor_per_step_ ? 1 : range_set_.count;
    for (std::size_t i = 0; i < reads; ++i) read_ranges();
    next_range_ += range_period_;
    if (next_range_ <= now) next_range_ = now + range_period_;
  }
  const auto report = [&r](const hal::Frame& f) {
    r.frame = true;
    r.image = f.image;
    r.frame_seq = f.seq;
    r.capture = f.stamp;
  };
  if (auto frame = dev_.camera.grab(core::Duration{0})) {
    counters_.frames_captured.fetch_add(1, std::memory_order_relaxed);
    if (stepped_) {
      if (stepped_->busy()) {  // the previous frame's output acts from now on
        hal::Frame previous;
        guider::VisionOutput out = stepped_->finish(previous);
        out.processed = now;
        publish_vision(previous, out);
        stepped_output_ = out;
        report(previous);
      }
      drain_commands();
      (void)to_vision_.read(vision_servo_report_);
      stepped_->start(std::move(*frame), vision_servo_report_, now);
    } else {
      process_frame(*frame);
      stepped_output_ = vision_.last_output();
      report(*frame);
    }
  } else if (!stepped_ || !stepped_->busy()) {
    drain_commands();  // commands still reach the worker between frames
  }
  r.vision = stepped_output_;
  r.servo = servo_tick(dev_.clock.now());
  return r;
}

// -------------------------------------------------------------- threaded --

void Pipeline::beat(std::size_t thread) noexcept {
  heartbeat_ns_[thread].store(core::to_ns(dev_.clock.now()), std::memory_order_relaxed);
}

void Pipeline::start_threads(const std::vector<ThreadTableEntry>& table, bool realtime,
                             std::vector<core::RtReport>& reports) {
  if (run_.exchange(true)) return;
  reports.assign(kThreads, core::RtReport{});
  std::array<std::atomic<bool>, kThreads> started{};
  const auto launch = [&](std::size_t index, auto body) {
    core::ThreadSpec spec{std::string(kThreadNames[index])};
    for (const auto& row : table)
      if (row.name == kThreadNames[index]) spec = row.spec();
    if (!realtime) spec = core::ThreadSpec{spec.name, core::SchedPolicy::kOther, 0, -1, spec.rate_hz};
    beat(index);
    running_thread_[index] = true;
    threads_[index] = std::thread([this, index, spec, body, &reports, &started] {
      reports[index] = core::apply_to_current_thread(spec);
      started[index].store(true, std::memory_order_release);
      started[index].notify_one();
      body();
    });
    started[index].wait(false, std::memory_order_acquire);
  };
  launch(kServo, [this] { servo_loop(servo_period_); });
  if (has_range_) launch(kRange, [this] { range_loop(range_period_); });
  launch(kVision, [this] { vision_loop(); });
  launch(kCapture, [this] { capture_loop(); });
}

void Pipeline::stop_threads() {
  if (!run_.exchange(false)) return;
  vision_wake_.fetch_add(1, std::memory_order_release);
  vision_wake_.notify_all();
  // Servo first so nothing commands the drive after shut_down() takes over.
  for (std::size_t i : {kServo, kRange, kVision, kCapture}) {
    if (threads_[i].joinable()) threads_[i].join();
    running_thread_[i] = false;
  }
}

void Pipeline::capture_loop() {
  while (run_.load(std::memory_order_acquire)) {
    std::optional<hal::Frame> f = dev_.camera.grab(kGrabTimeout);
    beat(kCapture);
    if (f) {
      counters_.frames_captured.fetch_add(1, std::memory_order_relaxed);
      (void)frames_.push(std::move(*f));
    } else {
      counters_.capture_timeouts.fetch_add(1, std::memory_order_relaxed);
      if (dev_.camera.end_of_stream()) {
        capture_done_.store(true, std::memory_order_release);
        // A finished replay keeps beating (idle) until told to stop.
        while (run_.load(std::memory_order_acquire)) {
          dev_.clock.sleep_until(dev_.clock.now() + kGrabTimeout);
          beat(kCapture);
          vision_wake_.fetch_add(1, std::memory_order_release);
          vision_wake_.notify_one();
        }
        return;
      }
    }
    // Wake the vision worker on every grab attempt, frame or not, so it
    // beats and takes commands even while the camera is silent.
    vision_wake_.fetch_add(1, std::memory_order_release);
    vision_wake_.notify_one();
  }
}

void Pipeline::vision_loop() {
  std::uint32_t seen = vision_wake_.load(std::memory_order_acquire);
  hal::Frame frame;
  while (run_.load(std::memory_order_acquire)) {
    vision_wake_.wait(seen, std::memory_order_acquire);
    seen = vision_wake_.load(std::memory_order_acquire);
    beat(kVision);
    // Always the newest frame: whatever waits behind it is older than what
    // the servo needs, and processing it first only adds latency (the
    // worker's throughput, hence the gaps the tracker sees, is the same).
    // This matters most after a slow frame, e.g. the tracker's init or a
    // re-detection pass.
    if (const std::size_t popped = frames_.try_pop_newest(frame); popped > 0) {
      counters_.frames_skipped.fetch_add(popped - 1, std::memory_order_relaxed);
      process_frame(frame);
      beat(kVision);
    } else {
      drain_commands();
    }
  }
}

void Pipeline::servo_loop(core::Duration period) {
  core::PeriodicSchedule sched(period, dev_.clock.now());
  while (run_.load(std::memory_order_acquire)) {
    dev_.clock.sleep_until(sched.deadline());
    const core::Timestamp now = dev_.clock.now();
    const core::Tick tick = sched.wake(now);
    jitter_.record(tick.lateness);
    if (tick.skipped > 0) {
      counters_.servo_overruns.fetch_add(1, std::memory_order_relaxed);
      counters_.servo_skipped_periods.fetch_add(tick.skipped, std::memory_order_relaxed);
    }
    (void)servo_tick(now);
    beat(kServo);
  }
}

void Pipeline::range_loop(core::Duration period) {
  core::PeriodicSchedule sched(period, dev_.clock.now());
  while (run_.load(std::memory_order_acquire)) {
    dev_.clock.sleep_until(sched.deadline());
    (void)sched.wake(dev_.clock.now());
    read_ranges();
    beat(kRange);
  }
}

bool Pipeline::heartbeats_fresh(core::Timestamp now, core::Duration max_age) const {
  return stale_thread(now, max_age).empty();
}

std::string Pipeline::stale_thread(core::Timestamp now, core::Duration max_age) const {
  for (std::size_t i = 0; i < kThreads; ++i) {
    if (!running_thread_[i]) continue;
    const core::Timestamp last = core::from_ns(heartbeat_ns_[i].load(std::memory_order_relaxed));
    if (now - last > max_age) return std::string(kThreadNames[i]);
  }
  return {};
}

// -------------------------------------------------------------- control --

guider::Refusal Pipeline::command(const guider::Command& c) {
  guider::VisionOutput latest;
  const guider::State state =
      vision_status_.read(latest) == core::MailboxRead::kEmpty ? guider::State::kIdle : latest.state;
  if (guider::Refusal r = vision_.validate(c, state)) return r;
  if (commands_.size() >= commands_.capacity()) return "command queue full: try again";
  (void)commands_.push(guider::Command{c});
  return nullptr;
}

std::uint64_t Pipeline::frames_dropped() const noexcept {
  return frames_.dropped() + counters_.frames_skipped.load(std::memory_order_relaxed) +
         dev_.camera.dropped_frames();
}

PipelineStatus Pipeline::status() {
  PipelineStatus& s = last_status_;
  if (vision_status_.read(s.vision) != core::MailboxRead::kEmpty) s.have_vision = true;
  if (servo_status_.read(s.servo) != core::MailboxRead::kEmpty) s.have_servo = true;
  if (s.have_servo && s.servo.stop_reason != nullptr) last_stop_reason_ = s.servo.stop_reason;
  s.last_stop_reason = last_stop_reason_;
  const auto get = [](const std::atomic<std::uint64_t>& a) { return a.load(std::memory_order_relaxed); };
  s.frames_captured = get(counters_.frames_captured);
  s.frames_processed = get(counters_.frames_processed);
  s.frames_dropped = frames_dropped();
  s.capture_timeouts = get(counters_.capture_timeouts);
  s.servo_cycles = get(counters_.servo_cycles);
  s.servo_overruns = get(counters_.servo_overruns);
  s.drive_errors = get(counters_.drive_errors);
  s.range_readings = get(counters_.range_readings);
  s.range_errors = get(counters_.range_errors);
  s.transitions_dropped = vision_.transitions_dropped();
  s.records_dropped = records_.dropped();
  s.latency_p50_ms = ms(latency_.percentile(0.5));
  s.latency_p99_ms = ms(latency_.percentile(0.99));
  s.latency_max_ms = ms(latency_.max());
  s.jitter_p50_ms = ms(jitter_.percentile(0.5));
  s.jitter_p99_ms = ms(jitter_.percentile(0.99));
  s.jitter_max_ms = ms(jitter_.max());
  s.vision_p50_ms = ms(vision_latency_.percentile(0.5));
  s.vision_p99_ms = ms(vision_latency_.percentile(0.99));
  s.search_passes = search_time_.count();
  s.search_p50_ms = ms(search_time_.percentile(0.5));
  s.search_p99_ms = ms(search_time_.percentile(0.99));
  s.search_max_ms = ms(search_time_.max());
  return s;
}

ShutdownReport Pipeline::shut_down() {
  stop_threads();
  stepped_.reset();  // a frame still in flight never reaches the servo
  ShutdownReport r;
  const core::Timestamp start = dev_.clock.now();
  const core::Duration timeout = std::chrono::milliseconds(params_.shutdown_timeout_ms);
  const core::Duration poll = std::chrono::milliseconds(10);
  for (;;) {
    const hal::Status cs = dev_.drive.command(core::WheelCommand{});
    hal::DriveFeedback fb;
    const hal::Status fs = dev_.drive.feedback(fb);
    if (fs == hal::Status::kOk && std::abs(fb.left.velocity_rad_s) <= params_.rest_velocity_rad_s &&
        std::abs(fb.right.velocity_rad_s) <= params_.rest_velocity_rad_s) {
      r.drives_confirmed = true;
      break;
    }
    if (dev_.clock.now() - start >= timeout) {
      r.summary = fmt::format("drives did not confirm rest within {} ms (command {}, feedback {})",
                              params_.shutdown_timeout_ms, hal::to_string(cs), hal::to_string(fs));
      break;
    }
    dev_.clock.sleep_until(dev_.clock.now() + poll);
  }
  r.waited_s = core::to_seconds(dev_.clock.now() - start);
  if (r.drives_confirmed)
    r.summary = fmt::format("zero commanded, drives at rest after {:.0f} ms", r.waited_s * 1e3);
  (void)dev_.drive.deactivate();
  (void)dev_.camera.deactivate();
  if (has_range_) (void)dev_.range->deactivate();
  return r;
}

}  // namespace followd::app
