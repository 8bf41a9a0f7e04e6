// SPDX-License-Identifier: Apache-2.0
#pragma once
// Modbus-RTU slave simulator of the dual-channel hub-motor driver (ZLAC8015D
// class): a libmodbus server with the register map of ModbusParams, two
// motors with first-order speed dynamics, and fault injection (fault words,
// a silent link, garbage or bad-CRC replies). It serves on one side of a pty
// pair it creates (the driver opens the other side by path, like a USB-RS485
// adapter), or on a real serial device.
//
// Behaviour modelled: control_mode must be velocity and the enable word
// written before the motors follow their targets; stop disables; a non-zero
// fault word disables and forces 0 rpm until the clear word; with
// comm_timeout_ms > 0, that long without a valid request disables the motors
// (the driver's communication-loss protection).
#include <atomic>
#include <cstdint>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include "core/time.hpp"
#include "hal/params.hpp"
#include "hal/status.hpp"

struct _modbus;
struct _modbus_mapping_t;

namespace followd::hal::sim {

struct ModbusSlaveSimOptions {
  ModbusParams bus;                    ///< slave id, baud, register map, scaling
  double motor_time_constant_s = 0.1;  ///< first-order lag of actual to target rpm
  int comm_timeout_ms = 0;             ///< 0: no communication-loss stop
  double garbage_probability = 1.0;    ///< share of replies corrupted while a link fault is set
  std::uint32_t seed = 1;              ///< garbage bytes are seeded: failures reproduce
};

enum class LinkFault : std::uint8_t {
  kNone,
  kSilent,   ///< requests are ignored: the master times out
  kGarbage,  ///< replies are random bytes of random length
  kBadCrc,   ///< replies have a plausible header and length but a wrong CRC
};

struct SimMotorState {
  double target_rpm = 0.0;  ///< last target written (motor direction)
  double actual_rpm = 0.0;
  double position_counts = 0.0;
  std::uint16_t fault_code = 0;
  bool enabled = false;
};

struct ModbusSlaveSimStats {
  std::uint64_t requests = 0;   ///< valid requests for our slave id
  std::uint64_t replies = 0;    ///< correct replies sent
  std::uint64_t corrupted = 0;  ///< garbage / bad-CRC replies sent
  std::uint64_t ignored = 0;    ///< requests dropped while silent
  std::uint64_t comm_loss_stops = 0;
  double max_abs_target_rpm = 0.0;  ///< largest |target| ever written: "did anything move?"
};

class ModbusSlaveSim {
 public:
  explicit ModbusSlaveSim(ModbusSlaveSimOptions options);
  ~ModbusSlaveSim();
  ModbusSlaveSim(const ModbusSlaveSim&) = delete;
  ModbusSlaveSim& operator=(const ModbusSlaveSim&) = delete;

  /// Creates a pty pair (openpty, raw mode) and serves on its master side;
  /// device_path() is the slave side for the driver. With `link_path`, also
  /// creates that symlink to it (replacing an old symlink, never a file).
  Status start_on_pty(const std::string& link_path = {});
  /// Serves on a real serial device (a second RS-485 adapter).
  Status start_on_device(const std::string& path);
  /// Stops serving and closes the line. Idempotent.
  void stop();

  [[nodiscard]] const std::string& device_path() const { return device_path_; }
  [[nodiscard]] std::string last_error() const;

  void set_link_fault(LinkFault fault);
  /// Sets a wheel's fault word (0 left, 1 right); the drive disables itself.
  void set_drive_fault(std::size_t wheel, std::uint16_t code);
  [[nodiscard]] SimMotorState motor(std::size_t wheel) const;
  [[nodiscard]] ModbusSlaveSimStats stats() const;
  [[nodiscard]] int control_mode() const;

 private:
  Status start(int fd, bool owns_connection);
  void serve();
  void handle(const std::uint8_t* request, int length);
  void apply_writes(const std::uint8_t* request);
  void apply_control_word(int value);
  void step_dynamics(core::Timestamp now);
  void publish_feedback();
  void send_corrupted(const std::uint8_t* request);
  int reg(int address) const;
  void set_reg(int address, std::uint16_t value);

  ModbusSlaveSimOptions opt_;
  _modbus* ctx_ = nullptr;
  _modbus_mapping_t* map_ = nullptr;
  int register_base_ = 0;
  int fd_ = -1;            ///< the line we serve on
  int pty_slave_fd_ = -1;  ///< kept open so the master never sees a hang-up
  bool owns_connection_ = false;
  std::string device_path_;
  std::string link_path_;
  std::thread thread_;
  std::atomic<bool> running_{false};

  mutable std::mutex mutex_;  ///< guards everything below (sim thread vs. test/bench)
  SimMotorState motors_[2];
  LinkFault link_fault_ = LinkFault::kNone;
  ModbusSlaveSimStats stats_;
  core::Timestamp last_step_{};
  core::Timestamp last_request_{};
  std::mt19937 rng_;
  std::string error_;
};

}  // namespace followd::hal::sim
