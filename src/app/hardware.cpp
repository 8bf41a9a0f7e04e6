// SPDX-License-Identifier: Apache-2.0
#include "app/hardware.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hal/linux/can_socket.hpp"
#include "hal/linux/canopen_drive.hpp"
#include "hal/linux/gpio_ultrasonic.hpp"
#include "hal/linux/modbus_drive.hpp"
#include "hal/linux/v4l2_camera.hpp"
#include "hal/sim/range_sensor.hpp"
#include "hal/sim/replay_camera.hpp"
#include "hal/sim/sim_drive.hpp"

namespace followd::app {
namespace {

[[noreturn]] void unavailable(std::string_view key, std::string_view backend, std::string_view why) {
  throw std::runtime_error(fmt::format("{} = \"{}\": {}", key, backend, why));
}

/// The CANopen drives together with the SocketCAN socket they talk through.
class SocketCanopenDrive final : public hal::Drive {
 public:
  explicit SocketCanopenDrive(const hal::CanopenParams& p) {
    std::string error;
    if (bus_.open(p.interface, error) != hal::Status::kOk)
      unavailable("drive.canopen.interface", p.interface, error);
    drive_ = std::make_unique<hal::canopen::CanopenDrive>(bus_, p);
  }
  hal::Status configure() override { return drive_->configure(); }
  hal::Status activate() override { return drive_->activate(); }
  hal::Status deactivate() override { return drive_->deactivate(); }
  hal::Status command(const core::WheelCommand& cmd) override { return drive_->command(cmd); }
  hal::Status feedback(hal::DriveFeedback& out) override { return drive_->feedback(out); }
  hal::Status clear_faults() override { return drive_->clear_faults(); }
  [[nodiscard]] std::vector<core::RtReport> thread_reports() const override {
    return drive_->thread_reports();
  }

 private:
  hal::can::SocketCan bus_;  // outlives drive_ (declared first, destroyed last)
  std::unique_ptr<hal::canopen::CanopenDrive> drive_;
};

}  // namespace

std::unique_ptr<hal::Camera> make_camera(const Config& cfg, hal::Clock& clock) {
  const std::string& b = cfg.camera_source.backend;
  if (b == "replay") return std::make_unique<hal::sim::ReplayCamera>(cfg.camera_source, clock);
  if (b == "v4l2") return std::make_unique<hal::v4l2::V4l2Camera>(cfg.camera_source);
  if (b == "sim") unavailable("camera.source.backend", b, "the simulated camera is driven by `followd sim`");
  unavailable("camera.source.backend", b, "this backend is not built into followd yet");
}

std::unique_ptr<hal::Drive> make_drive(const Config& cfg, hal::Clock& clock) {
  const std::string& b = cfg.drive.backend;
  if (b == "sim") return std::make_unique<hal::sim::SimDrive>(clock);
  if (b == "modbus") return std::make_unique<hal::modbus::ModbusDrive>(cfg.drive.modbus);
  if (b == "canopen") return std::make_unique<SocketCanopenDrive>(cfg.drive.canopen);
  unavailable("drive.backend", b, "this backend is not built into followd yet");
}

std::unique_ptr<hal::RangeSensor> make_range(const Config& cfg, hal::Clock& clock) {
  const std::string& b = cfg.range.backend;
  if (b == "none") return nullptr;
  if (b == "sim") {
    // Open space in front: every ping is "no echo" until a simulator
    // provides the truth (followd sim builds its own sensor).
    return std::make_unique<hal::sim::SimRangeSensor>(
        cfg.range, clock, [](std::size_t, core::Timestamp) { return std::optional<double>{}; });
  }
  if (b == "gpio") return std::make_unique<hal::gpio::GpioUltrasonic>(cfg.range);
  unavailable("range.backend", b, "this backend is not built into followd yet");
}

Hardware make_hardware(const Config& cfg, hal::Clock& clock) {
  Hardware hw;
  hw.range = make_range(cfg, clock);
  hw.camera = make_camera(cfg, clock);
  hw.drive = make_drive(cfg, clock);
  return hw;
}

}  // namespace followd::app
