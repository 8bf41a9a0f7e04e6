// SPDX-License-Identifier: Apache-2.0
#pragma once
// The one place that names concrete backends: builds the camera, drive and
// range sensors chosen in the configuration. Throws std::runtime_error with
// the config key and the reason when a backend cannot be built.
//
//   hal::MonotonicSystemClock clock;
//   app::Hardware hw = app::make_hardware(cfg, clock);
//   app::PipelineDevices dev{*hw.camera, *hw.drive, hw.range.get(), clock};
#include <memory>

#include "app/config.hpp"
#include "hal/camera.hpp"
#include "hal/clock.hpp"
#include "hal/drive.hpp"
#include "hal/range_sensor.hpp"

namespace followd::app {

struct Hardware {
  std::unique_ptr<hal::Camera> camera;
  std::unique_ptr<hal::Drive> drive;
  std::unique_ptr<hal::RangeSensor> range;  ///< nullptr for range.backend = "none"
};

/// The devices live on `clock` (a SteppedClock for deterministic replay).
[[nodiscard]] Hardware make_hardware(const Config& cfg, hal::Clock& clock);
[[nodiscard]] std::unique_ptr<hal::Camera> make_camera(const Config& cfg, hal::Clock& clock);
[[nodiscard]] std::unique_ptr<hal::Drive> make_drive(const Config& cfg, hal::Clock& clock);
[[nodiscard]] std::unique_ptr<hal::RangeSensor> make_range(const Config& cfg, hal::Clock& clock);

}  // namespace followd::app
