// SPDX-License-Identifier: Apache-2.0
// Seeded random frames: the decoders never crash, anything they accept
// re-encodes to the same message, and malformed frames never move a motor.
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "hal/linux/canopen_drive.hpp"
#include "hal/linux/canopen_protocol.hpp"
#include "hal/sim/can_bus.hpp"
#include "hal/sim/cia402_drive_sim.hpp"

using namespace followd;
using namespace followd::hal;
using namespace followd::hal::canopen;
using std::chrono::milliseconds;

namespace {

can::Frame random_frame(std::mt19937& rng, std::uint32_t id) {
  can::Frame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(rng() % 9);
  for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
  f.rtr = rng() % 16 == 0;
  f.extended = rng() % 16 == 0;
  f.error = rng() % 32 == 0;
  return f;
}

/// A frame addressed to drive `node` that no CANopen rule lets it act on.
can::Frame malformed_for(std::mt19937& rng, std::uint8_t node) {
  for (;;) {
    const std::uint32_t ids[] = {kNmtCobId, kRpdo1Base + node, kSdoRxBase + node,
                                 static_cast<std::uint32_t>(rng() % 0x800)};
    can::Frame f = random_frame(rng, ids[rng() % 4]);
    if (f.rtr || f.extended || f.error) return f;
    if (f.id == kNmtCobId) {
      if (f.len != 2) return f;
      continue;  // a 2-byte NMT may be a valid command: not malformed
    }
    if (f.id == kRpdo1Base + node) {
      if (f.len < 6) return f;  // the mapping needs 2 + 4 bytes
      continue;
    }
    if (f.id == kSdoRxBase + node) {
      if (f.len != 8) return f;
      const std::uint8_t cs = f.data[0] >> 5;
      if (cs == 0 || cs >= 5) return f;                  // segment / block / reserved specifiers
      if (cs == 1 && (f.data[0] & 0x02) == 0) return f;  // segmented download initiate
      continue;
    }
    if (f.id == kNmtCobId || f.id == kRpdo1Base + node || f.id == kSdoRxBase + node ||
        (f.id >= kHeartbeatBase && f.id < kHeartbeatBase + 128))
      continue;  // heartbeats would feed the consumer: not malformed
    return f;    // any other id is not addressed to the drive
  }
}

}  // namespace

TEST(CanFuzz, decoders_never_crash_and_accepted_frames_round_trip) {
  std::mt19937 rng(20261212);
  int accepted_sdo = 0;
  for (int i = 0; i < 200000; ++i) {
    const can::Frame f = random_frame(rng, rng() % 0x800);
    (void)parse_nmt(f);
    (void)parse_heartbeat(f);
    (void)parse_emcy(f);
    (void)decode_statusword(static_cast<std::uint16_t>(get_le(f.data.data(), 2)));
    for (bool from_server : {true, false}) {
      const auto m = parse_sdo(f, from_server);
      if (!m) continue;
      ++accepted_sdo;
      const std::uint8_t node = node_of(f.id, from_server ? kSdoTxBase : kSdoRxBase);
      const auto again = parse_sdo(make_sdo(node, *m, from_server), from_server);
      ASSERT_TRUE(again);
      EXPECT_EQ(again->kind, m->kind);
      EXPECT_EQ(again->index, m->index);
      EXPECT_EQ(again->subindex, m->subindex);
      EXPECT_EQ(again->value, m->value);
    }
    if (const auto e = parse_emcy(f)) {
      const auto again = parse_emcy(make_emcy(*e));
      ASSERT_TRUE(again);
      EXPECT_EQ(again->error_code, e->error_code);
    }
  }
  EXPECT_GT(accepted_sdo, 0);  // the generator does reach the accepting paths
}

TEST(CanFuzz, malformed_frames_never_move_the_simulated_drive) {
  sim::CanBus bus;
  auto master = bus.attach();
  auto end = bus.attach();
  sim::Cia402DriveSim drive(*end, 3);
  core::Timestamp t = core::from_ns(1'000'000'000);
  auto step = [&] { drive.poll(t += milliseconds(1)); };
  step();
  // Enable with a zero target and a large acceleration, as a master would.
  (void)master->send(make_sdo(3, {SdoKind::kDownloadRequest, obj::kModesOfOperation, 0, 3, 1}, false));
  (void)master->send(make_nmt(NmtCommand::kStart, 3));
  step();
  for (std::uint16_t c : {cw::kShutdown, cw::kSwitchOn, cw::kEnableOperation}) {
    can::Frame f;
    f.id = kRpdo1Base + 3;
    f.len = 6;
    put_le(&f.data[0], 2, c);
    (void)master->send(f);
    step();
  }
  ASSERT_EQ(drive.snapshot().state, DriveState::kOperationEnabled);
  std::mt19937 rng(7);
  for (int i = 0; i < 50000; ++i) {
    (void)master->send(malformed_for(rng, 3));
    if (i % 8 == 0) step();
  }
  step();
  const auto s = drive.snapshot();
  EXPECT_EQ(s.state, DriveState::kOperationEnabled);
  EXPECT_EQ(s.nmt, NmtState::kOperational);
  EXPECT_DOUBLE_EQ(s.velocity_counts_s, 0.0);
  EXPECT_DOUBLE_EQ(s.position_counts, 0.0);
  EXPECT_GT(s.malformed_frames, 0U);
}

TEST(CanFuzz, malformed_feedback_frames_are_ignored_by_the_master) {
  sim::CanBus bus;
  auto master_end = bus.attach();
  auto left_end = bus.attach();
  auto right_end = bus.attach();
  auto noise_end = bus.attach();
  sim::Cia402DriveSim left(*left_end, 1);
  sim::Cia402DriveSim right(*right_end, 2);
  sim::Cia402SimThread sims({&left, &right}, milliseconds(1));
  CanopenParams p;
  p.sdo_timeout_ms = 500;
  p.state_change_timeout_ms = 2000;
  p.feedback_stale_ms = 300;
  p.drive_heartbeat_lost_ms = 1000;
  CanopenDrive drive(*master_end, p);
  ASSERT_EQ(drive.configure(), Status::kOk) << drive.last_error();
  ASSERT_EQ(drive.activate(), Status::kOk) << drive.last_error();
  ASSERT_EQ(drive.command({0.0, 0.0}), Status::kOk);
  std::mt19937 rng(11);
  for (int i = 0; i < 3000; ++i) {
    // Drive -> master COB-IDs with a length or flag the configured PDOs,
    // EMCY and heartbeat never have.
    const std::uint32_t ids[] = {kTpdo1Base + 1, kTpdo2Base + 2, kEmcyBase + 1, kHeartbeatBase + 2};
    can::Frame f = random_frame(rng, ids[rng() % 4]);
    f.error = false;
    const bool wrong_len = (f.id == kTpdo1Base + 1 && f.len != 6) || (f.id == kTpdo2Base + 2 && f.len != 4) ||
                           (f.id == kEmcyBase + 1 && f.len != 8) ||
                           (f.id == kHeartbeatBase + 2 && f.len != 1);
    if (!wrong_len && !f.rtr && !f.extended) f.rtr = true;
    (void)noise_end->send(f);
    if (i % 16 == 0) std::this_thread::sleep_for(milliseconds(1));
  }
  std::this_thread::sleep_for(milliseconds(50));
  EXPECT_FALSE(drive.fault_latched()) << drive.last_error();
  EXPECT_GT(drive.counters().ignored, 0U);
  EXPECT_DOUBLE_EQ(left.snapshot().velocity_counts_s, 0.0);
  EXPECT_DOUBLE_EQ(right.snapshot().velocity_counts_s, 0.0);
}
