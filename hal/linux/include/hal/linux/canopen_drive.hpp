// SPDX-License-Identifier: Apache-2.0
#pragma once
// Two CiA 402 drives (left and right wheel) in profile velocity mode over a
// CAN transport, as a hal::Drive. We are the CANopen master:
//  - configure(): NMT reset communication, SDO set-up of each drive (CiA 402
//    device type check, mode 3, profile ramps, our heartbeat as consumer
//    0x1016 with loss reaction 0x6007, their heartbeat 0x1017, RPDO1 =
//    controlword + target velocity, TPDO1 = statusword + velocity actual,
//    TPDO2 = position actual), NMT start.
//  - activate(): shutdown 0x06 -> switch on 0x07 -> enable operation 0x0F.
//  - deactivate(): quick stop (ramp to zero), repeated until both drives
//    confirm it, then disable voltage (retried if the send is refused).
//  - a receive thread (fl-canopen) decodes PDO/EMCY/heartbeat, produces our
//    heartbeat, and supervises: drive fault, EMCY, lost drive heartbeat,
//    stale feedback or a bus-off latch a fault that quick-stops both drives
//    before anything else; clear_faults() and activate() recover.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "core/rt_thread.hpp"
#include "hal/drive.hpp"
#include "hal/linux/can_transport.hpp"
#include "hal/linux/canopen_protocol.hpp"
#include "hal/linux/canopen_sdo_client.hpp"
#include "hal/params.hpp"

namespace followd::hal::canopen {

class CanopenDrive final : public Drive {
 public:
  /// `bus` must outlive the drive. Nothing is sent before configure().
  CanopenDrive(can::Transport& bus, const CanopenParams& params);
  ~CanopenDrive() override;
  CanopenDrive(const CanopenDrive&) = delete;
  CanopenDrive& operator=(const CanopenDrive&) = delete;

  Status configure() override;
  Status activate() override;
  Status deactivate() override;
  /// Real-time safe: two RPDOs, no waiting. kDeviceFault while a fault is latched.
  Status command(const core::WheelCommand& cmd) override;
  /// kNoData before the first feedback after activation, kDeviceFault while
  /// a fault is latched (out still filled), kTimeout when feedback is stale.
  Status feedback(DriveFeedback& out) override;
  /// Fault reset on both drives and clears our latched fault; activate() again
  /// to move. kDeviceFault when a drive stays in Fault.
  Status clear_faults() override;

  /// Why the last call failed or why the fault was latched (not real-time).
  [[nodiscard]] std::string last_error() const;
  struct Counters {
    std::uint64_t frames = 0;        ///< frames received
    std::uint64_t ignored = 0;       ///< malformed or unexpected frames addressed to us
    std::uint64_t error_frames = 0;  ///< CAN controller error frames
    std::uint64_t emcy = 0;
  };
  [[nodiscard]] Counters counters() const;
  [[nodiscard]] bool fault_latched() const noexcept { return fault_.load(); }
  /// What the kernel granted the bus thread fl-canopen (SCHED_FIFO
  /// bus_thread_priority or a refusal with its reason); empty before
  /// configure() started it.
  [[nodiscard]] std::vector<core::RtReport> thread_reports() const override;

 private:
  struct Node {
    std::uint8_t id = 0;
    double sign = 1.0;
    std::uint16_t statusword = 0;
    bool have_status = false;
    std::int32_t velocity_counts = 0;
    std::int32_t position_counts = 0;
    core::Timestamp feedback_stamp{};  // last TPDO1
    core::Timestamp heartbeat_stamp{};
    NmtState nmt = NmtState::kBootUp;
    bool booted = false;          // boot-up seen since the last reset
    std::uint16_t emcy_code = 0;  // latest EMCY (0 after an error reset)
  };
  void run();
  void dispatch(const can::Frame& f);
  void supervise(core::Timestamp now);
  void latch_fault(const char* reason, const Node* node);
  static can::Frame rpdo_frame(const Node& n, std::uint16_t controlword, std::int32_t velocity_counts);
  void send_rpdo(const Node& n, std::uint16_t controlword, std::int32_t velocity_counts);
  void send_until_sent(const Node& n, std::uint16_t controlword);
  Status configure_node(const Node& n);
  Status sdo_write(const Node& n, std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size);
  /// Waits until `pred(state)` holds for both nodes; kTimeout otherwise.
  template <class Pred>
  Status wait_both(Pred pred, core::Duration timeout);
  Status step_both(std::uint16_t controlword, DriveState target, const char* step);
  void set_error(std::string text);
  [[nodiscard]] std::int32_t to_counts(const Node& n, double rad_s) const;

  can::Transport& bus_;
  const CanopenParams p_;
  SdoClient sdo_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> active_{false};
  std::atomic<bool> configured_{false};
  std::atomic<bool> fault_{false};
  std::atomic<bool> stopping_{false};  // deactivation in progress: the supervisor may not fault it
  mutable std::mutex mutex_;           // guards the nodes, counters and texts
  std::condition_variable changed_;
  Node nodes_[2];  // [0] left, [1] right
  core::Timestamp activated_at_{};
  Counters counters_;
  std::string error_;
  core::RtReport thread_report_;
};

}  // namespace followd::hal::canopen
