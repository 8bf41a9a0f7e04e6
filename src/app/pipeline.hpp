// SPDX-License-Identifier: Apache-2.0
#pragma once
// The running guider: camera -> vision worker -> servo stage -> drive, with
// the ultrasonic sensors on the side. One object, two ways to run it:
//
//  * threaded (`followd run`, `replay --realtime`): fl-capture, fl-vision,
//    fl-servo, fl-range threads joined by a drop-oldest SPSC ring (frames) and
//    latest-value mailboxes (measurements, ranges, servo reports);
//
//      app::Pipeline p(cfg, devices, vision, servo);
//      p.bring_up(error);                       // configure + activate devices
//      p.start_threads(cfg.daemon.threads, realtime, reports);
//      p.command({guider::CommandKind::kStart, false, {}});   // control thread
//      ... p.status(); p.pop_transition(t); p.pop_record(r); p.heartbeats_fresh(...)
//      p.stop_threads();
//      p.shut_down();                           // zero, wait for the drives, deactivate
//
//  * stepped (`replay --deterministic`, `followd sim`): one thread, one servo
//    period per step() on a hal::sim::SteppedClock; the same stages, the same
//    mailboxes, the same per-frame records, so both modes give comparable
//    output and the stepped one is bit-for-bit reproducible.
//
//      app::Pipeline p(cfg, devices_with_stepped_clock, vision, servo);
//      p.bring_up(error);
//      p.command(start);                        // applied on the next frame
//      while (!camera.end_of_stream()) { const app::StepResult s = p.step(); ... }
//      p.shut_down();
//
// The pipeline borrows everything; the caller owns devices and stages and
// keeps them alive until shut_down() returns.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/daemon_params.hpp"
#include "core/histogram.hpp"
#include "core/mailbox.hpp"
#include "core/periodic.hpp"
#include "core/rt_thread.hpp"
#include "core/spsc_ring.hpp"
#include "guider/servo_stage.hpp"
#include "guider/vision_worker.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/drive.hpp"
#include "hal/range_sensor.hpp"

namespace followd::app {

struct PipelineDevices {
  hal::Camera& camera;
  hal::Drive& drive;
  hal::RangeSensor* range = nullptr;  ///< nullptr: no range sensors
  hal::Clock& clock;
};

/// What the servo did with one frame: one line of replay output. Pushed when
/// the servo first acts on a frame (any state), so there is one per frame.
struct FrameRecord {
  core::Timestamp capture{};
  std::uint64_t frame_seq = 0;
  guider::State state = guider::State::kIdle;
  core::Measurement measurement{};
  core::Twist twist{};
  core::WheelCommand wheels{};
  const char* stop_reason = nullptr;
  core::Timestamp command{};  ///< servo tick that first acted on the frame
};

/// Monotonic counters (relaxed atomics: written by one thread each).
struct PipelineCounters {
  std::atomic<std::uint64_t> frames_captured{0};
  std::atomic<std::uint64_t> frames_processed{0};
  std::atomic<std::uint64_t> frames_skipped{0};  ///< passed over for a newer one by fl-vision
  std::atomic<std::uint64_t> capture_timeouts{0};
  std::atomic<std::uint64_t> servo_cycles{0};
  std::atomic<std::uint64_t> servo_overruns{0};
  std::atomic<std::uint64_t> servo_skipped_periods{0};
  std::atomic<std::uint64_t> drive_errors{0};  ///< failed command() or feedback()
  std::atomic<std::uint64_t> range_readings{0};
  std::atomic<std::uint64_t> range_errors{0};
  std::atomic<std::uint64_t> commands_refused{0};  ///< refused on the vision thread
};

/// Everything `status` shows; assembled on the control thread.
struct PipelineStatus {
  guider::VisionOutput vision{};
  guider::ServoOutput servo{};
  bool have_vision = false;
  bool have_servo = false;
  std::uint64_t frames_captured = 0, frames_processed = 0, frames_dropped = 0;
  std::uint64_t capture_timeouts = 0, servo_cycles = 0, servo_overruns = 0;
  std::uint64_t drive_errors = 0, range_readings = 0, range_errors = 0;
  std::uint64_t transitions_dropped = 0, records_dropped = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0, latency_max_ms = 0;
  double jitter_p50_ms = 0, jitter_p99_ms = 0, jitter_max_ms = 0;
  double vision_p50_ms = 0, vision_p99_ms = 0;                     ///< capture -> measurement
  std::uint64_t search_passes = 0;                                 ///< re-detection passes run
  double search_p50_ms = 0, search_p99_ms = 0, search_max_ms = 0;  ///< their wall time
  const char* last_stop_reason = nullptr;
};

struct StepResult {
  bool frame = false;             ///< a frame's vision output reached the servo this step
  cv::Mat image;                  ///< that frame (shared, not copied), for annotation
  std::uint64_t frame_seq = 0;    ///< its sequence number
  core::Timestamp capture{};      ///< its capture stamp
  guider::VisionOutput vision{};  ///< latest (new when `frame`)
  guider::ServoOutput servo{};
};

struct ShutdownReport {
  bool drives_confirmed = false;  ///< feedback showed both wheels at rest before the time-out
  double waited_s = 0.0;
  std::string summary;
};

/// The latest reading of each ultrasonic sensor (fl-range -> fl-servo).
struct RangeSet {
  std::array<core::RangeReading, 4> readings{};
  std::uint8_t count = 0;
};

class Pipeline {
 public:
  /// `servo_period`: the servo loop's period, the one the control law
  /// integrates with (1 / app::servo_params(cfg).rate_hz), so loop and law
  /// cannot disagree.
  Pipeline(const DaemonParams& params, PipelineDevices devices, guider::VisionWorker& vision,
           guider::ServoStage& servo, core::Duration servo_period);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// Configures and activates range sensors, camera, drive (in that order,
  /// so the motors are energised last). On failure everything already up is
  /// deactivated and `error` names the device and status.
  [[nodiscard]] bool bring_up(std::string& error);

  // ---- threaded mode
  /// Starts the four threads with the given specs (looked up by name).
  /// `realtime`: apply policy/CPU/priority; otherwise names only. Reports
  /// what each thread got (filled once the threads have started).
  void start_threads(const std::vector<ThreadTableEntry>& table, bool realtime,
                     std::vector<core::RtReport>& reports);
  /// Stops and joins the threads (servo last but one, capture last).
  void stop_threads();
  /// True when every running thread has beaten within `max_age` of `now`.
  [[nodiscard]] bool heartbeats_fresh(core::Timestamp now, core::Duration max_age) const;
  /// Name of the first stale thread, for the log ("" when all fresh).
  [[nodiscard]] std::string stale_thread(core::Timestamp now, core::Duration max_age) const;
  /// The capture thread has seen the end of a finite source.
  [[nodiscard]] bool capture_finished() const noexcept {
    return capture_done_.load(std::memory_order_acquire);
  }

  // ---- stepped mode
  /// One servo period: sleeps (steps) the clock to the next deadline, reads
  /// the range sensors when due, processes a frame if the camera has one,
  /// runs the servo stage and commands the drive.
  StepResult step();
  /// Stepped mode, before the first step(): process each frame on a helper
  /// thread while the caller goes on stepping (and, in a simulator, renders
  /// the next frame: both cores busy). The output of frame k reaches the
  /// servo at the step that grabs frame k+1, before that frame is processed,
  /// so every measurement acts one camera period after its capture (a real
  /// camera-to-vision latency is of that order); without this it acts at
  /// the step that captured it (zero latency). Deterministic either way:
  /// the hand-over happens at a fixed clock time whatever the wall time, and
  /// commands and the servo report reach the worker only at frame starts.
  void set_pipelined_vision(bool on);
  /// Stepped mode: how often a range sensor is read. false (default): every
  /// sensor each fl-range period, as the simulated sensors answer at once
  /// (the simulator's behaviour before the interleaved round). true: one
  /// sensor per period, in turn, as fl-range does with real sensors (each
  /// reading replaced every sensors x period: 150 ms for three).
  void set_stepped_range_round(bool one_sensor_per_period) { one_sensor_per_step_ = one_sensor_per_period; }
  /// The two halves of step(), for a caller that schedules them itself
  /// (a simulator rendering its own frames). Same code the threads run.
  /// process_frame: pending commands, then the vision worker on `frame`.
  void process_frame(hal::Frame& frame);
  /// servo_tick: mailboxes -> servo stage -> drive command. Real-time safe.
  guider::ServoOutput servo_tick(core::Timestamp now);

  /// Called on the vision thread after every processed frame, with the
  /// frame and its output (e.g. to annotate a video). Not real-time: it may
  /// allocate, and its time adds to the worker's. Set before start_threads().
  using FrameObserver = std::function<void(const hal::Frame&, const guider::VisionOutput&)>;
  void set_frame_observer(FrameObserver observer) { observer_ = std::move(observer); }

  // ---- either mode (control thread)
  /// Queues an operator command for the vision worker. Refused (nothing
  /// changes) when invalid in the current state or the queue is full.
  [[nodiscard]] guider::Refusal command(const guider::Command& c);
  [[nodiscard]] PipelineStatus status();
  [[nodiscard]] bool pop_transition(guider::Transition& t) { return vision_.pop_transition(t); }
  [[nodiscard]] bool pop_record(FrameRecord& r) { return records_.try_pop(r); }
  /// Commands zero, waits for the drives to report rest (or the time-out),
  /// deactivates drive, camera, range. Call after stop_threads() (threaded).
  ShutdownReport shut_down();

  [[nodiscard]] const core::LatencyHistogram& latency() const noexcept { return latency_; }
  [[nodiscard]] const core::LatencyHistogram& jitter() const noexcept { return jitter_; }
  [[nodiscard]] const PipelineCounters& counters() const noexcept { return counters_; }
  /// Frames captured but not yet taken by the vision worker.
  [[nodiscard]] std::size_t frames_queued() const noexcept { return frames_.size(); }
  /// Frames lost between capture and vision (ring drops, frames passed over
  /// for a newer one, camera drops).
  [[nodiscard]] std::uint64_t frames_dropped() const noexcept;

 private:
  void capture_loop();
  void vision_loop();
  void servo_loop(core::Duration period);
  void range_loop(core::Duration period);

  void drain_commands();
  void publish_vision(const hal::Frame& frame, const guider::VisionOutput& out);
  void read_ranges();
  void beat(std::size_t thread) noexcept;

  DaemonParams params_;
  PipelineDevices dev_;
  guider::VisionWorker& vision_;
  guider::ServoStage& servo_;
  bool has_range_ = false;

  // Hand-offs.
  core::SpscRing<hal::Frame, 4> frames_;               // fl-capture -> fl-vision
  core::SpscRing<guider::Command, 16> commands_;       // control -> fl-vision
  core::Mailbox<guider::VisionOutput> to_servo_;       // fl-vision -> fl-servo
  core::Mailbox<guider::VisionOutput> vision_status_;  // fl-vision -> control
  core::Mailbox<guider::ServoReport> to_vision_;       // fl-servo -> fl-vision
  core::Mailbox<guider::ServoOutput> servo_status_;    // fl-servo -> control
  core::Mailbox<RangeSet> ranges_;                     // fl-range -> fl-servo
  core::SpscRing<FrameRecord, 512> records_;           // fl-servo -> control

  // Servo-thread state (also used by step()).
  guider::VisionOutput servo_vision_{};
  bool servo_has_vision_ = false;
  RangeSet servo_ranges_{};
  RangeSet range_set_{};  // fl-range's own: the latest reading of each sensor
  hal::RangeRoundRobin range_rounds_;
  bool one_sensor_per_step_ = false;
  hal::Status last_command_status_ = hal::Status::kOk;
  guider::ServoReport vision_servo_report_{};  // fl-vision's copy
  FrameObserver observer_;

  // Stepped mode.
  class SteppedVision;                      // the pipelined helper thread
  std::unique_ptr<SteppedVision> stepped_;  ///< set: pipelined (set_pipelined_vision)
  guider::VisionOutput stepped_output_{};   ///< the latest output published by step()
  std::optional<core::PeriodicSchedule> step_schedule_;
  core::Timestamp next_range_{};
  core::Duration range_period_{};
  core::Duration servo_period_{};

  // Threads.
  static constexpr std::size_t kCapture = 0, kVision = 1, kServo = 2, kRange = 3, kThreads = 4;
  std::array<std::thread, kThreads> threads_;
  std::array<std::atomic<std::int64_t>, kThreads> heartbeat_ns_{};
  std::array<bool, kThreads> running_thread_{};
  std::atomic<bool> run_{false};
  std::atomic<bool> capture_done_{false};
  std::atomic<std::uint32_t> vision_wake_{0};

  // Status.
  PipelineCounters counters_;
  core::LatencyHistogram latency_;         ///< capture -> first command acting on the frame
  core::LatencyHistogram vision_latency_;  ///< capture -> measurement published
  core::LatencyHistogram jitter_;          ///< servo wake-up lateness
  core::LatencyHistogram search_time_;     ///< wall time of each re-detection pass
  PipelineStatus last_status_{};
  const char* last_stop_reason_ = nullptr;
};

}  // namespace followd::app
