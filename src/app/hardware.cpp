// SPDX-License-Identifier: Apache-2.0
#include "app/hardware.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hal/linux/modbus_drive.hpp"
#include "hal/sim/range_sensor.hpp"
#include "hal/sim/replay_camera.hpp"
#include "hal/sim/sim_drive.hpp"

namespace followd::app {
namespace {

[[noreturn]] void unavailable(std::string_view key, std::string_view backend, std::string_view why) {
  throw std::runtime_error(fmt::format("{} = \"{}\": {}", key, backend, why));
}

}  // namespace

std::unique_ptr<hal::Camera> make_camera(const Config& cfg, hal::Clock& clock) {
  const std::string& b = cfg.camera_source.backend;
  if (b == "replay") return std::make_unique<hal::sim::ReplayCamera>(cfg.camera_source, clock);
  if (b == "sim") unavailable("camera.source.backend", b, "the simulated camera is driven by `followd sim`");
  unavailable("camera.source.backend", b, "this backend is not built into followd yet");
}

std::unique_ptr<hal::Drive> make_drive(const Config& cfg, hal::Clock& clock) {
  const std::string& b = cfg.drive.backend;
  if (b == "sim") return std::make_unique<hal::sim::SimDrive>(clock);
  if (b == "modbus") return std::make_unique<hal::modbus::ModbusDrive>(cfg.drive.modbus);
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
