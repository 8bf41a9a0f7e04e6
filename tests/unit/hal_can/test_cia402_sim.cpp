// SPDX-License-Identifier: Apache-2.0
// The drive simulator driven frame by frame on simulated time (no threads).
#include <gtest/gtest.h>

#include <optional>

#include "hal/linux/canopen_protocol.hpp"
#include "hal/sim/can_bus.hpp"
#include "hal/sim/cia402_drive_sim.hpp"

using namespace followd;
using namespace followd::hal;
using namespace followd::hal::canopen;
using std::chrono::milliseconds;

namespace {

class SimFixture : public ::testing::Test {
 protected:
  static constexpr std::uint8_t kNode = 4;
  sim::CanBus bus;
  std::unique_ptr<sim::CanBus::Endpoint> master = bus.attach();
  std::unique_ptr<sim::CanBus::Endpoint> drive_end = bus.attach();
  sim::Cia402DriveSim drive{*drive_end, kNode};
  core::Timestamp t = core::from_ns(1'000'000'000);

  void SetUp() override {
    run_for(milliseconds(1));
    drain();
  }
  void run_for(core::Duration d) {
    for (auto end = t + d; t < end; t += milliseconds(1)) drive.poll(t);
  }
  void drain() {
    can::Frame f;
    while (master->receive(f, core::Duration::zero()) == Status::kOk) {
    }
  }
  /// Sends an SDO request, lets the drive answer, returns its reply.
  std::optional<SdoMessage> sdo(const SdoMessage& req) {
    drain();
    (void)master->send(make_sdo(kNode, req, false));
    run_for(milliseconds(1));
    can::Frame f;
    while (master->receive(f, core::Duration::zero()) == Status::kOk)
      if (f.id == kSdoTxBase + kNode) return parse_sdo(f, true);
    return std::nullopt;
  }
  std::uint32_t write(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    const auto r = sdo({SdoKind::kDownloadRequest, index, sub, v, size});
    if (!r) return 0xFFFFFFFF;
    return r->kind == SdoKind::kAbort ? r->value : 0;
  }
  void rpdo(std::uint16_t cw, std::int32_t velocity) {
    can::Frame f;
    f.id = kRpdo1Base + kNode;
    f.len = 6;
    put_le(&f.data[0], 2, cw);
    put_le(&f.data[2], 4, static_cast<std::uint32_t>(velocity));
    (void)master->send(f);
    run_for(milliseconds(1));
  }
  std::optional<Emergency> find_emcy() {
    can::Frame f;
    while (master->receive(f, core::Duration::zero()) == Status::kOk)
      if (auto e = parse_emcy(f)) return e;
    return std::nullopt;
  }
  /// Operational, enabled, velocity mode, accel 1000 counts/s^2, quick stop 4000.
  void enable() {
    ASSERT_EQ(write(obj::kModesOfOperation, 0, 3, 1), 0U);
    ASSERT_EQ(write(obj::kProfileAcceleration, 0, 1000, 4), 0U);
    ASSERT_EQ(write(obj::kProfileDeceleration, 0, 1000, 4), 0U);
    ASSERT_EQ(write(obj::kQuickStopDeceleration, 0, 4000, 4), 0U);
    (void)master->send(make_nmt(NmtCommand::kStart, kNode));
    run_for(milliseconds(1));
    rpdo(cw::kShutdown, 0);
    rpdo(cw::kSwitchOn, 0);
    rpdo(cw::kEnableOperation, 0);
    ASSERT_EQ(drive.snapshot().state, DriveState::kOperationEnabled);
  }
};

}  // namespace

TEST_F(SimFixture, boots_into_pre_operational_and_reports_a_402_device) {
  EXPECT_EQ(drive.snapshot().nmt, NmtState::kPreOperational);
  EXPECT_EQ(drive.snapshot().state, DriveState::kSwitchOnDisabled);
  const auto r = sdo({SdoKind::kUploadRequest, obj::kDeviceType, 0, 0, 0});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->kind, SdoKind::kUploadResponse);
  EXPECT_EQ(r->value & 0xFFFF, 402U);
}

TEST_F(SimFixture, sdo_errors_are_answered_with_the_right_abort_codes) {
  EXPECT_EQ(write(0x2000, 0, 1, 4), kSdoNoObject);
  EXPECT_EQ(write(obj::kConsumerHeartbeat, 9, 1, 4), kSdoNoSubindex);
  EXPECT_EQ(write(obj::kStatusword, 0, 1, 2), kSdoReadOnly);
  EXPECT_EQ(write(obj::kControlword, 0, 1, 4), kSdoLengthMismatch);   // controlword is 2 bytes
  EXPECT_EQ(write(obj::kModesOfOperation, 0, 1, 1), kSdoValueRange);  // only mode 3 is simulated
  // Mapping while the PDO is valid violates CiA 301's procedure.
  EXPECT_EQ(write(obj::kTpdo1Map, 0, 0, 1), kSdoDeviceState);
  ASSERT_EQ(write(obj::kTpdo1Comm, 1, kPdoCobIdInvalid | (kTpdo1Base + kNode), 4), 0U);
  ASSERT_EQ(write(obj::kTpdo1Map, 0, 0, 1), 0U);
  ASSERT_EQ(write(obj::kTpdo1Map, 1, pdo_map_entry(obj::kProfileAcceleration, 0, 32), 4), 0U);
  EXPECT_EQ(write(obj::kTpdo1Map, 0, 1, 1), kSdoNotMappable);  // 0x6083 is not mappable here
}

TEST_F(SimFixture, velocity_ramps_at_the_profile_acceleration) {
  enable();
  rpdo(cw::kEnableOperation, 500);
  run_for(milliseconds(249));
  // 1000 counts/s^2 for 0.25 s (250 polls of 1 ms after the RPDO) = 250 counts/s.
  EXPECT_NEAR(drive.snapshot().velocity_counts_s, 250.0, 2.0);
  run_for(milliseconds(400));
  EXPECT_DOUBLE_EQ(drive.snapshot().velocity_counts_s, 500.0);
}

TEST_F(SimFixture, lost_master_heartbeat_quick_stops_the_drive) {
  ASSERT_EQ(write(obj::kConsumerHeartbeat, 1, (127U << 16) | 100U, 4), 0U);  // master 127, 100 ms
  ASSERT_EQ(write(obj::kAbortConnectionOption, 0, 3, 2), 0U);                // 3 = quick stop
  enable();
  rpdo(cw::kEnableOperation, 400);
  for (int i = 0; i < 10; ++i) {  // 0.5 s of 50 ms heartbeats: ramp done (400 / 1000 = 0.4 s)
    (void)master->send(make_heartbeat(127, NmtState::kOperational));
    run_for(milliseconds(50));
  }
  ASSERT_DOUBLE_EQ(drive.snapshot().velocity_counts_s, 400.0);
  drain();
  // The last heartbeat was seen 50 ms ago; 49 ms more stays within 100 ms.
  run_for(milliseconds(49));
  EXPECT_EQ(drive.snapshot().heartbeat_losses, 0U);
  EXPECT_EQ(drive.snapshot().state, DriveState::kOperationEnabled);
  run_for(milliseconds(3));
  EXPECT_EQ(drive.snapshot().heartbeat_losses, 1U);
  EXPECT_EQ(drive.snapshot().state, DriveState::kQuickStopActive);
  const auto e = find_emcy();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->error_code, kEmcyHeartbeat);
  // Quick stop at 4000 counts/s^2 from 400 counts/s takes 0.1 s.
  run_for(milliseconds(105));
  EXPECT_DOUBLE_EQ(drive.snapshot().velocity_counts_s, 0.0);
  EXPECT_EQ(drive.snapshot().state, DriveState::kSwitchOnDisabled);
}

TEST_F(SimFixture, injected_fault_sends_emcy_and_stops_in_fault_until_reset) {
  enable();
  rpdo(cw::kEnableOperation, 200);
  run_for(milliseconds(300));
  drain();
  drive.inject_fault(kEmcyOverCurrent);
  run_for(milliseconds(1));
  const auto e = find_emcy();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->error_code, kEmcyOverCurrent);
  EXPECT_EQ(drive.snapshot().state, DriveState::kFaultReactionActive);
  run_for(milliseconds(60));  // 200 counts/s at 4000 counts/s^2: 50 ms
  EXPECT_EQ(drive.snapshot().state, DriveState::kFault);
  EXPECT_DOUBLE_EQ(drive.snapshot().velocity_counts_s, 0.0);
  rpdo(cw::kEnableOperation, 200);  // commands are ignored in Fault
  EXPECT_EQ(drive.snapshot().state, DriveState::kFault);
  rpdo(cw::kFaultReset, 0);  // rising edge of bit 7
  EXPECT_EQ(drive.snapshot().state, DriveState::kSwitchOnDisabled);
  EXPECT_EQ(drive.snapshot().error_code, 0U);
}

TEST_F(SimFixture, pdos_are_ignored_unless_operational) {
  rpdo(cw::kShutdown, 0);  // still pre-operational
  EXPECT_EQ(drive.snapshot().state, DriveState::kSwitchOnDisabled);
}
