// SPDX-License-Identifier: Apache-2.0
#pragma once
// Dual-channel hub-motor driver (ZLAC8015D class) over Modbus-RTU with
// libmodbus. A bus thread (fl-modbus) owns the serial line: every cycle_ms it
// writes both target rpm registers in one request and reads the 8-register
// feedback block, so command() and feedback() never touch the line and stay
// real-time safe (atomics only).
//
// Faults latch and stop the motors first: a fault word from the driver, or
// max_consecutive_failures failed transactions in a row (time-out, CRC,
// exception reply), make the bus thread write 0 rpm and the stop control word
// until it succeeds; command() then returns kDeviceFault / kBusError until
// clear_faults(). If the line itself is dead, only the driver's own
// communication-loss protection can stop the wheels: configure it.
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "hal/drive.hpp"
#include "hal/modbus_registers.hpp"
#include "hal/params.hpp"

struct _modbus;  // libmodbus context (modbus_t), kept out of this header

namespace followd::hal::modbus {

struct ModbusDriveStats {
  std::uint64_t transactions = 0;  ///< successful requests
  std::uint64_t timeouts = 0;      ///< no (complete) reply within response_timeout_ms
  std::uint64_t crc_errors = 0;
  std::uint64_t exceptions = 0;    ///< Modbus exception replies
  std::uint64_t other_errors = 0;  ///< malformed reply, wrong slave, I/O error
  std::uint32_t consecutive_failures = 0;
  bool bus_fault = false;    ///< latched: too many failures in a row
  bool drive_fault = false;  ///< latched: a fault word was non-zero
};

class ModbusDrive final : public Drive {
 public:
  explicit ModbusDrive(const ModbusParams& p);
  ~ModbusDrive() override;
  ModbusDrive(const ModbusDrive&) = delete;
  ModbusDrive& operator=(const ModbusDrive&) = delete;

  /// Opens the serial port, sets the response and byte time-outs, and reads
  /// the feedback block once to check the driver answers. kUnavailable (port)
  /// or kTimeout / kBusError (no sane answer), with last_error().
  Status configure() override;
  /// Velocity mode, 0 rpm, enable; starts fl-modbus. kDeviceFault (fault word
  /// set: clear_faults() first) or kBusError, with last_error().
  Status activate() override;
  /// Stops fl-modbus, writes 0 rpm and the stop word. Idempotent.
  Status deactivate() override;

  /// Real-time safe: stores the targets for the next bus cycle.
  Status command(const core::WheelCommand& cmd) override;
  /// Real-time safe: the latest decoded feedback block (stamp: reply time).
  Status feedback(DriveFeedback& out) override;
  /// Writes the clear-fault word and re-enables (from fl-modbus when active).
  Status clear_faults() override;

  [[nodiscard]] ModbusDriveStats stats() const;
  [[nodiscard]] std::string last_error() const;
  /// The response time-out libmodbus actually uses, read back from its context.
  [[nodiscard]] int response_timeout_ms() const;

 private:
  enum class Io : std::uint8_t { kOk, kFailed };
  Io write_register(int address, int value);
  Io write_targets(modbus::TargetRegisters t);
  Io read_feedback();
  Io record(int rc);
  template <class Fn>
  Io with_retries(Fn&& transaction);
  void set_error(std::string message);
  Status do_clear_faults();
  Status enable_sequence();
  void bus_loop();
  void bus_cycle();
  void latch_stop();

  ModbusParams params_;
  _modbus* ctx_ = nullptr;
  std::thread bus_thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> active_{false};
  std::atomic<bool> clear_requested_{false};

  // command(): both target registers packed in one word, so a cycle never
  // sends a left target of one command with the right target of another.
  std::atomic<std::uint32_t> targets_{0};
  std::atomic<std::int64_t> command_stamp_ns_{0};

  // feedback(): a seqlock over atomics (odd sequence = write in progress).
  std::atomic<std::uint32_t> fb_seq_{0};
  std::atomic<double> fb_vel_[2]{};
  std::atomic<double> fb_pos_[2]{};
  std::atomic<std::uint32_t> fb_fault_[2]{};
  std::atomic<std::int64_t> fb_stamp_ns_{0};
  std::atomic<bool> fb_valid_{false};

  std::atomic<std::uint64_t> transactions_{0}, timeouts_{0}, crc_errors_{0}, exceptions_{0}, other_errors_{0};
  std::atomic<std::uint32_t> consecutive_failures_{0};
  std::atomic<bool> bus_fault_{false};
  std::atomic<bool> drive_fault_{false};
  bool stop_acknowledged_ = false;  ///< fl-modbus only: stop written since the fault

  mutable std::mutex error_mutex_;
  std::string error_;
};

}  // namespace followd::hal::modbus
