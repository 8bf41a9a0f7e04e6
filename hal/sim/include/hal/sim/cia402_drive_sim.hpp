// SPDX-License-Identifier: Apache-2.0
#pragma once
// A simulated CiA 402 drive node on any CAN transport (the in-memory bus or
// SocketCAN): NMT slave with boot-up and heartbeat producer (0x1017),
// heartbeat consumer (0x1016) with the abort-connection reaction (0x6007),
// expedited SDO server over an object dictionary subset, one RPDO and two
// TPDOs with CiA 301 mapping rules, the CiA 402 power state machine, profile
// velocity mode with profile acceleration/deceleration and quick-stop ramp
// (quick stop option 2: ramp down, then switch on disabled), and EMCY on
// injected faults. Product code: used by tests, `followd bench --simulate`
// and the followd-drive-sim executable.
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "hal/linux/can_transport.hpp"
#include "hal/linux/canopen_protocol.hpp"

namespace followd::hal::sim {

class Cia402DriveSim {
 public:
  Cia402DriveSim(can::Transport& bus, std::uint8_t node_id);

  /// Handles every received frame, then advances the motor and the timers to
  /// `now` (boot-up message on the first call). Call at about 1 kHz.
  void poll(core::Timestamp now);

  /// Simulates a drive fault (e.g. canopen::kEmcyOverCurrent): EMCY, fault
  /// reaction ramp, then Fault until a fault reset. Thread-safe.
  void inject_fault(std::uint16_t emcy_code);

  struct Snapshot {
    canopen::DriveState state = canopen::DriveState::kNotReadyToSwitchOn;
    canopen::NmtState nmt = canopen::NmtState::kBootUp;
    double velocity_counts_s = 0.0;
    double position_counts = 0.0;
    std::uint16_t error_code = 0;        ///< 0x603F
    std::uint32_t heartbeat_losses = 0;  ///< consumer time-outs seen
    std::uint32_t emcy_sent = 0;
    std::uint32_t malformed_frames = 0;  ///< ignored frames addressed to us
  };
  [[nodiscard]] Snapshot snapshot() const;
  [[nodiscard]] std::uint8_t node_id() const noexcept { return node_; }

 private:
  struct Entry {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint8_t size;  // bytes
    bool writable;
    bool mappable;
    std::uint32_t value;
  };
  struct Pdo {
    std::uint16_t comm;  // 0x1400 / 0x1800 / 0x1801
    std::uint16_t map;   // 0x1600 / 0x1A00 / 0x1A01
    core::Timestamp next_tx{};
  };
  void reset_dictionary(bool communication_only);
  Entry* find(std::uint16_t index, std::uint8_t sub);
  [[nodiscard]] std::uint32_t od(std::uint16_t index, std::uint8_t sub);
  void set_od(std::uint16_t index, std::uint8_t sub, std::uint32_t v);
  std::uint32_t write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size);
  std::uint32_t check_mapping(const Pdo& pdo, std::uint8_t count);
  void handle(const can::Frame& f, core::Timestamp now);
  void handle_nmt(canopen::NmtCommand c, core::Timestamp now);
  void handle_sdo(const canopen::SdoMessage& m);
  void handle_rpdo(const can::Frame& f);
  void send_tpdo(const Pdo& pdo);
  void apply_controlword(std::uint16_t cw);
  void enter_fault(std::uint16_t code);
  void emcy(std::uint16_t code);
  void boot(core::Timestamp now);
  void advance(core::Timestamp now);
  void publish();
  void send(const can::Frame& f);

  can::Transport& bus_;
  const std::uint8_t node_;
  mutable std::mutex mutex_;
  std::vector<Entry> dict_;
  std::vector<Pdo> rpdos_;
  std::vector<Pdo> tpdos_;
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;
  canopen::DriveState state_ = canopen::DriveState::kNotReadyToSwitchOn;
  std::uint16_t last_cw_ = 0;
  double velocity_ = 0.0;  // counts/s
  double position_ = 0.0;  // counts
  std::optional<core::Timestamp> last_poll_;
  core::Timestamp next_heartbeat_{};
  std::optional<core::Timestamp> consumer_last_;  // armed once a heartbeat arrived
  std::atomic<std::uint16_t> pending_fault_{0};
  std::uint16_t error_code_ = 0;
  std::uint32_t heartbeat_losses_ = 0;
  std::uint32_t emcy_sent_ = 0;
  std::uint32_t malformed_ = 0;
};

/// Polls simulated drives from one thread at `period` until destroyed.
class Cia402SimThread {
 public:
  Cia402SimThread(std::vector<Cia402DriveSim*> sims, core::Duration period);
  ~Cia402SimThread();
  Cia402SimThread(const Cia402SimThread&) = delete;
  Cia402SimThread& operator=(const Cia402SimThread&) = delete;

 private:
  std::vector<Cia402DriveSim*> sims_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace followd::hal::sim
