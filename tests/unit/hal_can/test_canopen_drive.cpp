// SPDX-License-Identifier: Apache-2.0
// The CANopen master against two simulated drives on the in-memory bus, in
// real time (the master has its own receive thread). Pass/fail never
// depends on speed: every wait is bounded by a configured time-out.
#include <gtest/gtest.h>

#include <thread>

#include "hal/linux/canopen_drive.hpp"
#include "hal/sim/can_bus.hpp"
#include "hal/sim/can_bus_gate.hpp"
#include "hal/sim/cia402_drive_sim.hpp"

using namespace followd;
using namespace followd::hal;
using namespace followd::hal::canopen;
using std::chrono::milliseconds;

namespace {

struct Rig {
  sim::CanBus bus;
  std::unique_ptr<sim::CanBus::Endpoint> master_end = bus.attach();
  std::unique_ptr<sim::CanBus::Endpoint> left_end = bus.attach();
  std::unique_ptr<sim::CanBus::Endpoint> right_end = bus.attach();
  sim::CanBusGate gate{*master_end};
  sim::Cia402DriveSim left{*left_end, 1};
  sim::Cia402DriveSim right{*right_end, 2};
  sim::Cia402SimThread sims{{&left, &right}, milliseconds(1)};
  // Time-outs generous for a loaded machine (ctest -j2 next to a qemu guest
  // or a sanitizer build): a scheduling gap of a few hundred ms must not
  // trip a supervision the test did not provoke, or the first latched
  // reason would be "stale" instead of the one under test. The order the
  // tests rely on is kept: feedback stale (1 s) before drive lost (3 s).
  CanopenParams params = [] {
    CanopenParams p;
    p.sdo_timeout_ms = 1000;
    p.state_change_timeout_ms = 5000;
    p.feedback_stale_ms = 1000;
    p.drive_heartbeat_lost_ms = 3000;
    p.drive_heartbeat_timeout_ms = 1000;  // the drives' consumer time-out for the master
    return p;
  }();
};

/// Deadline for every wait below: far above any bound in the rig, so only
/// a behaviour that never happens fails, never a slow one.
constexpr auto kPatience = milliseconds(15000);

/// Polls `pred` every ms for up to `limit`.
template <class Pred>
bool eventually(Pred pred, core::Duration limit) {
  const auto end = core::MonotonicClock::now() + limit;
  while (core::MonotonicClock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(milliseconds(1));
  }
  return pred();
}

/// Commands `rad_s` on both wheels until both simulated motors turn at over
/// 90 % of it (651.9 counts per rad/s; the right one is mounted inverted).
bool spin_up(CanopenDrive& drive, Rig& rig, double rad_s) {
  const double counts_s = 0.9 * rad_s * 651.9;
  return eventually(
      [&] {
        (void)drive.command({rad_s, rad_s});
        return std::abs(rig.left.snapshot().velocity_counts_s) > counts_s &&
               std::abs(rig.right.snapshot().velocity_counts_s) > counts_s;
      },
      kPatience);
}

/// Configures and enables both drives and spins them up to 3 rad/s: where the
/// stop, fault and heartbeat tests start.
::testing::AssertionResult enabled_and_spinning(CanopenDrive& drive, Rig& rig) {
  if (drive.configure() != Status::kOk)
    return ::testing::AssertionFailure() << "configure: " << drive.last_error();
  if (drive.activate() != Status::kOk)
    return ::testing::AssertionFailure() << "activate: " << drive.last_error();
  if (!spin_up(drive, rig, 3.0)) return ::testing::AssertionFailure() << "the wheels never reached 3 rad/s";
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(CanopenDrive, command_is_refused_before_activation) {
  Rig rig;
  CanopenDrive drive(rig.gate, rig.params);
  EXPECT_EQ(drive.command({1.0, 1.0}), Status::kNotActive);
  EXPECT_EQ(drive.activate(), Status::kNotActive);  // not configured
}

TEST(CanopenDrive, brings_up_both_drives_and_follows_commands) {
  Rig rig;
  CanopenDrive drive(rig.gate, rig.params);
  ASSERT_EQ(drive.configure(), Status::kOk) << drive.last_error();
  // The master configured the simulated drives over SDO.
  EXPECT_EQ(rig.left.snapshot().nmt, NmtState::kOperational);
  ASSERT_EQ(drive.activate(), Status::kOk) << drive.last_error();
  EXPECT_EQ(rig.left.snapshot().state, DriveState::kOperationEnabled);
  EXPECT_EQ(rig.right.snapshot().state, DriveState::kOperationEnabled);
  // +2 rad/s on both wheels; the right drive is mounted inverted (default),
  // so its motor must turn at -2 rad/s * 651.9 counts/(rad/s) = -1303.8 counts/s.
  ASSERT_EQ(drive.command({2.0, 2.0}), Status::kOk);
  DriveFeedback fb;
  EXPECT_TRUE(eventually(
      [&] {
        (void)drive.command({2.0, 2.0});
        return drive.feedback(fb) == Status::kOk && std::abs(fb.left.velocity_rad_s - 2.0) < 0.01 &&
               std::abs(fb.right.velocity_rad_s - 2.0) < 0.01;
      },
      kPatience));
  EXPECT_NEAR(rig.right.snapshot().velocity_counts_s, -1304.0, 1.0);
  EXPECT_GT(fb.left.position_rad, 0.0);
  ASSERT_EQ(drive.deactivate(), Status::kOk) << drive.last_error();
  EXPECT_EQ(rig.left.snapshot().state, DriveState::kSwitchOnDisabled);
  EXPECT_DOUBLE_EQ(rig.left.snapshot().velocity_counts_s, 0.0);
  EXPECT_EQ(drive.command({1.0, 1.0}), Status::kNotActive);
}

// A full transmit queue refuses a frame now and then (the qemu kernel test
// once recorded a drive that never got the master's stop): deactivate()
// repeats the quick stop until both drives confirm it, well within the
// state-change time-out, instead of waiting it out and cutting the voltage
// of a wheel that is still turning.
TEST(CanopenDrive, deactivate_repeats_a_refused_quick_stop_until_confirmed) {
  Rig rig;
  CanopenDrive drive(rig.gate, rig.params);
  ASSERT_TRUE(enabled_and_spinning(drive, rig));
  rig.gate.refuse_sends(0x200 + 2, 2);  // the right drive's next two RPDO1: the quick stop
  ASSERT_EQ(drive.deactivate(), Status::kOk) << drive.last_error();
  EXPECT_EQ(rig.right.snapshot().state, DriveState::kSwitchOnDisabled);
  EXPECT_DOUBLE_EQ(rig.right.snapshot().velocity_counts_s, 0.0);
  EXPECT_EQ(rig.left.snapshot().state, DriveState::kSwitchOnDisabled);
}

TEST(CanopenDrive, drive_fault_latches_and_stops_the_other_wheel) {
  Rig rig;
  CanopenDrive drive(rig.gate, rig.params);
  ASSERT_TRUE(enabled_and_spinning(drive, rig));
  rig.left.inject_fault(kEmcyOverCurrent);
  ASSERT_TRUE(eventually([&] { return drive.fault_latched(); }, kPatience));
  EXPECT_EQ(drive.command({3.0, 3.0}), Status::kDeviceFault);
  // The healthy right drive was quick-stopped by the master.
  EXPECT_TRUE(eventually([&] { return rig.right.snapshot().velocity_counts_s == 0.0; }, kPatience));
  DriveFeedback fb;
  EXPECT_EQ(drive.feedback(fb), Status::kDeviceFault);
  EXPECT_TRUE(fb.left.fault);
  EXPECT_EQ(fb.left.fault_code, kEmcyOverCurrent);
  EXPECT_NE(drive.last_error().find("0x2310"), std::string::npos) << drive.last_error();
  // Recovery: fault reset, then enable again.
  ASSERT_EQ(drive.clear_faults(), Status::kOk) << drive.last_error();
  ASSERT_EQ(drive.activate(), Status::kOk) << drive.last_error();
  EXPECT_EQ(drive.command({1.0, 1.0}), Status::kOk);
}

TEST(CanopenDrive, heartbeat_loss_stops_drives_on_their_own) {
  Rig rig;
  CanopenDrive drive(rig.gate, rig.params);
  ASSERT_TRUE(enabled_and_spinning(drive, rig));
  rig.gate.cut_transmit(true);  // the master "dies": no heartbeat, no commands
  EXPECT_TRUE(eventually(
      [&] { return rig.left.snapshot().heartbeat_losses > 0 && rig.right.snapshot().heartbeat_losses > 0; },
      kPatience));
  EXPECT_TRUE(eventually(
      [&] {
        return rig.left.snapshot().velocity_counts_s == 0.0 && rig.right.snapshot().velocity_counts_s == 0.0;
      },
      kPatience));
  EXPECT_EQ(rig.left.snapshot().state, DriveState::kSwitchOnDisabled);
  // The master hears the drives' EMCY 0x8130 and latches a fault too.
  EXPECT_TRUE(eventually([&] { return drive.fault_latched(); }, kPatience));
  rig.gate.cut_transmit(false);
}

TEST(CanopenDrive, silent_bus_is_detected_as_stale_feedback) {
  Rig rig;
  CanopenDrive drive(rig.gate, rig.params);
  ASSERT_EQ(drive.configure(), Status::kOk) << drive.last_error();
  ASSERT_EQ(drive.activate(), Status::kOk) << drive.last_error();
  ASSERT_EQ(drive.command({1.0, 1.0}), Status::kOk);
  rig.gate.cut_receive(true);
  EXPECT_TRUE(eventually([&] { return drive.fault_latched(); }, kPatience));
  EXPECT_NE(drive.last_error().find("stale"), std::string::npos) << drive.last_error();
  // The quick stop the master sent still reached the drives.
  EXPECT_TRUE(eventually([&] { return rig.left.snapshot().velocity_counts_s == 0.0; }, kPatience));
  rig.gate.cut_receive(false);
}

TEST(CanopenDrive, missing_drive_fails_configure_with_a_clear_message) {
  sim::CanBus bus;
  auto end = bus.attach();
  CanopenParams p;
  p.state_change_timeout_ms = 100;
  CanopenDrive drive(*end, p);
  EXPECT_EQ(drive.configure(), Status::kUnavailable);
  EXPECT_NE(drive.last_error().find("no boot-up"), std::string::npos) << drive.last_error();
}
