// SPDX-License-Identifier: Apache-2.0
#pragma once
// HAL devices over the simulated world, so the daemon's pipeline runs
// unchanged against it: a camera that renders the robot's view, a drive that
// moves the plant, ultrasonic sensors that ray-cast. All use the simulation
// clock (a SteppedClock) for time stamps.
#include <array>
#include <cstdint>
#include <optional>

#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/drive.hpp"
#include "hal/params.hpp"
#include "hal/range_sensor.hpp"
#include "sim/plant.hpp"
#include "sim/renderer.hpp"
#include "sim/world.hpp"

namespace followd::sim {

/// Maps the simulation clock to scenario time (seconds since the start).
struct SimTime {
  const hal::Clock& clock;
  core::Timestamp start;
  [[nodiscard]] double now_s() const { return core::to_seconds(clock.now() - start); }
};

/// Renders the view of the plant's pose at the clock's time, at the camera
/// rate: grab() never blocks (in a stepped simulation the frame is "captured"
/// now) and returns a frame only when one is due, the first at activation,
/// then every 1/rate_hz on average (slot k is due k / rate_hz after activation;
/// a poll on a 10 ms servo step takes it at the first step at or after that).
class WorldCamera final : public hal::Camera {
 public:
  WorldCamera(Renderer& renderer, DiffDrivePlant& plant, SimTime time, double rate_hz)
      : renderer_(renderer), plant_(plant), time_(time), rate_hz_(rate_hz) {}
  hal::Status configure() override { return hal::Status::kOk; }
  hal::Status activate() override;
  hal::Status deactivate() override;
  std::optional<hal::Frame> grab(core::Duration timeout) override;
  [[nodiscard]] std::uint64_t dropped_frames() const override { return 0; }
  /// Wall time spent rendering so far (for the run's time budget).
  [[nodiscard]] double render_wall_s() const noexcept { return render_wall_s_; }

  /// Where and when a frame was rendered: the ground truth of a frame whose
  /// vision output arrives later (pipelined stepping) is evaluated there.
  struct Capture {
    std::uint64_t seq = 0;
    double t_s = 0.0;
    Pose2 robot;
  };
  /// One of the last kCaptures frames by sequence number (nullopt: older).
  [[nodiscard]] std::optional<Capture> capture(std::uint64_t seq) const;

 private:
  Renderer& renderer_;
  DiffDrivePlant& plant_;
  SimTime time_;
  double rate_hz_;
  core::Timestamp first_due_{};
  std::uint64_t next_slot_ = 0;  ///< the next frame slot not yet delivered
  std::uint64_t seq_ = 0;
  static constexpr std::size_t kCaptures = 8;
  std::array<Capture, kCaptures> captures_{};
  double render_wall_s_ = 0.0;
  bool active_ = false;
};

/// The plant's wheels behind the hal::Drive lifecycle.
class PlantDrive final : public hal::Drive {
 public:
  PlantDrive(DiffDrivePlant& plant, SimTime time) : plant_(plant), time_(time) {}
  hal::Status configure() override { return hal::Status::kOk; }
  hal::Status activate() override;
  hal::Status deactivate() override;
  hal::Status command(const core::WheelCommand& cmd) override;
  hal::Status feedback(hal::DriveFeedback& out) override;
  hal::Status clear_faults() override { return hal::Status::kOk; }
  /// Commands received while active (for the metrics).
  [[nodiscard]] std::uint64_t commands() const noexcept { return commands_; }

 private:
  DiffDrivePlant& plant_;
  SimTime time_;
  bool active_ = false;
  std::uint64_t commands_ = 0;
};

/// True range from an ultrasonic sensor mounted on the plant as `mount`
/// says (the daemon's own [[range.sensors]] entry, so the simulated robot
/// carries the sensors the servo believes it has): the nearest hit of seven
/// rays across the beam, or nullopt beyond `max_range_m`. Integrates the
/// plant to `t_s` first.
[[nodiscard]] std::optional<double> ultrasonic_truth(const World& world, DiffDrivePlant& plant,
                                                     const hal::UltrasonicSensorParams& mount,
                                                     double max_range_m, double t_s);

}  // namespace followd::sim
