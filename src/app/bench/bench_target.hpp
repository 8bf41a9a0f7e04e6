// SPDX-License-Identifier: Apache-2.0
#pragma once
// What `followd bench` runs against: a hal::Drive plus the fault-injection
// hooks its backend supports. One implementation per drive backend
// (canopen_target.cpp, modbus_target.cpp); the scenarios (bench_runner.cpp)
// only see this interface.
#include <memory>
#include <optional>
#include <string>

#include "core/geometry.hpp"
#include "core/time.hpp"
#include "hal/drive.hpp"
#include "hal/params.hpp"

namespace followd::app::bench {

/// A hook either worked, cannot run on this target (skipped), or failed.
struct Hook {
  bool supported = true;
  bool ok = true;
  std::string why;  ///< set when unsupported or failed
  static Hook unsupported(std::string reason) { return {false, true, std::move(reason)}; }
  static Hook failed(std::string reason) { return {true, false, std::move(reason)}; }
};

class BenchTarget {
 public:
  virtual ~BenchTarget() = default;
  [[nodiscard]] virtual hal::Drive& drive() = 0;
  [[nodiscard]] virtual std::string backend() const = 0;
  [[nodiscard]] virtual std::string last_error() const = 0;

  /// Makes the left drive report a fault (simulated drives only).
  virtual Hook inject_drive_fault() = 0;
  /// The master stops hearing the drives (true) / hears them again.
  virtual Hook set_bus_silence(bool on) = 0;
  /// The master stops sending anything, as if its process hung (true) / resumes.
  virtual Hook set_master_stopped(bool on) = 0;
  /// How the master-stopped fault is produced on this backend (for the report).
  [[nodiscard]] virtual std::string master_stopped_method() const = 0;

  /// The drives must stop on their own within this after the master stopped
  /// at `speed_rad_s` (their loss time-out plus the braking ramp).
  [[nodiscard]] virtual core::Duration master_loss_stop_bound(double speed_rad_s) const = 0;
  /// The master must report a fault within this after the bus went silent.
  [[nodiscard]] virtual core::Duration silence_detect_bound() const = 0;
  /// The drives must stop within this after a fault stop at `speed_rad_s`.
  [[nodiscard]] virtual core::Duration fault_stop_bound(double speed_rad_s) const = 0;

  /// Wheel speeds (rad/s) as the drives themselves have them, never the
  /// master's own (possibly frozen) feedback: the simulator's state when
  /// simulated; real CAN drives: what they report on the bus to a monitor of
  /// the bench's own (a second socket decoding TPDO1). Modbus on a real
  /// driver: the master's latest reading (a point-to-point link has no
  /// second listener). nullopt when nothing recent is known.
  [[nodiscard]] virtual std::optional<core::WheelCommand> wheel_speeds() = 0;
};

struct TargetOptions {
  bool simulate = false;
  std::string can_interface;  ///< --can
  std::string serial_path;    ///< --serial
  /// --fault-command: with real drives, a shell command that makes the left
  /// drive fault (followd-drive-sim: `kill -USR1 PID`); empty = not possible.
  std::string fault_command;
};

/// Builds the CANopen target (simulated drives on the in-memory bus, or on
/// the interface when it exists). Throws std::runtime_error naming the problem.
std::unique_ptr<BenchTarget> make_canopen_target(const hal::CanopenParams& p, const TargetOptions& o);
/// Builds the Modbus target (simulated driver on a pty pair with --simulate).
std::unique_ptr<BenchTarget> make_modbus_target(const hal::ModbusParams& p, const TargetOptions& o);

}  // namespace followd::app::bench
