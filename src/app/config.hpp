// SPDX-License-Identifier: Apache-2.0
#pragma once
// The daemon's whole configuration: one TOML file, one section per module.
// Each section's keys, ranges, units and docs are declared next to its Params
// struct (describe()); this file only assembles them.
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/daemon_params.hpp"
#include "core/camera_model.hpp"
#include "guider/params.hpp"
#include "hal/params.hpp"
#include "redetect/params.hpp"
#include "servo/params.hpp"
#include "track/params.hpp"

namespace followd::app {

struct Config {
  core::CameraParams camera;
  hal::CameraSourceParams camera_source;  // [camera.source]
  core::RobotParams robot;
  track::TrackerParams tracker;
  redetect::RedetectParams redetect;
  servo::ServoParams servo;
  guider::GuiderParams guider;
  hal::DriveParams drive;
  hal::RangeParams range;
  DaemonParams daemon;
};

void describe(core::FieldVisitor& f, Config& c);
/// Fails `servo.range_fresh_s` when the range sensors' round (hal::range_timing
/// at fl-range's rate) lets a reading get older than it (part of describe()).
void check_range_freshness(core::FieldVisitor& f, const Config& c);

/// The servo law's parameters, with the two values whose keys live
/// elsewhere (one key per setting): `rate_hz` from the fl-servo row of
/// [[daemon.threads]] (the loop's real rate) and `search_timeout_s` from
/// [guider] (the state machine owns the search and its time-out).
[[nodiscard]] servo::ServoParams servo_params(const Config& c);

/// Every problem found in a file, each "FILE:LINE:COL: key 'a.b': reason".
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<std::string> problems);
  [[nodiscard]] const std::vector<std::string>& problems() const noexcept { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// Parses and validates `path`. Keys not in the file keep their defaults;
/// unknown keys, wrong types and out-of-range values throw ConfigError.
[[nodiscard]] Config load_config(const std::filesystem::path& path);
/// Same, from text (`origin` names it in messages).
[[nodiscard]] Config parse_config(std::string_view text, const std::string& origin);

/// Loads any describe()d structure (e.g. a simulator scenario) from TOML
/// with the same validation and messages as the configuration: unknown keys,
/// wrong types and out-of-range values throw ConfigError.
void parse_fields(std::string_view text, const std::string& origin,
                  const std::function<void(core::FieldVisitor&)>& describe_root);
void load_fields(const std::filesystem::path& path,
                 const std::function<void(core::FieldVisitor&)>& describe_root);

/// The configuration as a TOML document, every key commented with its
/// documentation, unit, range and default.
[[nodiscard]] std::string print_config(const Config& c);

}  // namespace followd::app
