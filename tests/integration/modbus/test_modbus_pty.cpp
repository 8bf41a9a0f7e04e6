// SPDX-License-Identifier: Apache-2.0
// The libmodbus driver against the libmodbus slave simulator over a real pty.
// Waits are "until a condition holds, at most 15 s": no timing is judged, and
// a loaded machine (ctest -j2 next to a qemu guest) only makes them slower.
#include <chrono>
#include <functional>
#include <thread>

#include <gtest/gtest.h>

#include "hal/linux/modbus_drive.hpp"
#include "hal/sim/modbus_slave.hpp"

using namespace std::chrono_literals;
using followd::core::WheelCommand;
using followd::hal::DriveFeedback;
using followd::hal::ModbusParams;
using followd::hal::Status;
using followd::hal::modbus::ModbusDrive;
using followd::hal::modbus::rpm_to_rad_s;
using followd::hal::sim::LinkFault;
using followd::hal::sim::ModbusSlaveSim;
using followd::hal::sim::ModbusSlaveSimOptions;

namespace {

bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds limit = 15s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return condition();
}

class ModbusPty : public ::testing::Test {
 protected:
  void SetUp() override {
    // The test machine is shared by a whole team's builds: the slower end of
    // the 20-50 ms range, and 20 failures in a row before a fault, so that a
    // simulator thread starved for a few hundred ms is not mistaken for a
    // dead bus in tests about something else. Tests of the bus fault itself
    // tighten it (fault_after_failures).
    params_.response_timeout_ms = 50;
    params_.max_consecutive_failures = 20;
    ModbusSlaveSimOptions o;
    o.bus = params_;
    o.motor_time_constant_s = 0.05;
    o.seed = 42;
    sim_ = std::make_unique<ModbusSlaveSim>(o);
    ASSERT_EQ(sim_->start_on_pty(), Status::kOk) << sim_->last_error();
    params_.serial_port = sim_->device_path();
    drive_ = std::make_unique<ModbusDrive>(params_);
  }
  void TearDown() override {
    drive_.reset();
    sim_.reset();
  }
  /// Before bring_up(): a driver that latches the bus fault after `n`
  /// failed transactions in a row (the link faults below are permanent, so
  /// the count is reached however slow the machine).
  void fault_after_failures(int n) {
    params_.max_consecutive_failures = n;
    drive_ = std::make_unique<ModbusDrive>(params_);
  }
  void bring_up() {
    ASSERT_EQ(drive_->configure(), Status::kOk) << drive_->last_error();
    ASSERT_EQ(drive_->activate(), Status::kOk) << drive_->last_error();
  }
  /// Keeps commanding `cmd` (as the servo loop would) until `condition`.
  bool command_until(WheelCommand cmd, const std::function<bool()>& condition) {
    return eventually([&] {
      (void)drive_->command(cmd);
      return condition();
    });
  }

  ModbusParams params_;  // right motor inverted (default)
  std::unique_ptr<ModbusSlaveSim> sim_;
  std::unique_ptr<ModbusDrive> drive_;
};

}  // namespace

TEST_F(ModbusPty, response_timeout_is_the_configured_one_not_libmodbus_default) {
  ASSERT_EQ(drive_->configure(), Status::kOk) << drive_->last_error();
  EXPECT_EQ(drive_->response_timeout_ms(), 50);  // as configured; libmodbus would use 500
}

TEST_F(ModbusPty, activation_selects_velocity_mode_and_enables) {
  bring_up();
  EXPECT_EQ(sim_->control_mode(), params_.registers.mode_velocity);
  EXPECT_TRUE(sim_->motor(0).enabled);
  EXPECT_TRUE(sim_->motor(1).enabled);
}

TEST_F(ModbusPty, wheels_follow_commanded_rad_s_in_one_target_write) {
  bring_up();
  // 1.0472 rad/s = 10.000 rpm. Right -1.0472 rad/s = -10 rpm, and the right
  // motor is mounted mirrored (invert_right), so its register gets +10.
  const WheelCommand cmd{rpm_to_rad_s(10.0), rpm_to_rad_s(-10.0)};
  ASSERT_TRUE(command_until(cmd,
                            [&] {
                              DriveFeedback fb;
                              return drive_->feedback(fb) == Status::kOk &&
                                     std::abs(fb.left.velocity_rad_s - cmd.left_rad_s) < 0.01 &&
                                     std::abs(fb.right.velocity_rad_s - cmd.right_rad_s) < 0.01;
                            }))
      << "timeouts " << drive_->stats().timeouts << " crc " << drive_->stats().crc_errors << ": "
      << drive_->last_error() << "; sim actual " << sim_->motor(0).actual_rpm;
  EXPECT_DOUBLE_EQ(sim_->motor(0).target_rpm, 10.0);
  EXPECT_DOUBLE_EQ(sim_->motor(1).target_rpm, 10.0);
  DriveFeedback fb;
  ASSERT_EQ(drive_->feedback(fb), Status::kOk);
  // Positions in robot direction: left forward grows; the right motor turned
  // +10 rpm in its own counts, which is backwards for the robot.
  EXPECT_GT(fb.left.position_rad, 0.0);
  EXPECT_LT(fb.right.position_rad, 0.0);
  EXPECT_GT(fb.stamp.time_since_epoch().count(), 0);
}

TEST_F(ModbusPty, silent_slave_times_out_into_a_latched_bus_fault) {
  fault_after_failures(5);
  bring_up();
  sim_->set_link_fault(LinkFault::kSilent);
  ASSERT_TRUE(eventually([&] { return drive_->stats().bus_fault; }))
      << "timeouts: " << drive_->stats().timeouts;
  const auto s = drive_->stats();
  EXPECT_GE(s.timeouts, 5U);  // max_consecutive_failures, all of them time-outs
  EXPECT_EQ(drive_->command({1.0, 1.0}), Status::kBusError);
  EXPECT_NE(drive_->last_error().find("failed transactions in a row"), std::string::npos)
      << drive_->last_error();
  // The link returns: the fault stays latched and the stop word goes out
  // before anything else.
  sim_->set_link_fault(LinkFault::kNone);
  ASSERT_TRUE(eventually([&] { return !sim_->motor(0).enabled && !sim_->motor(1).enabled; }));
  EXPECT_EQ(drive_->command({1.0, 1.0}), Status::kBusError);
  EXPECT_EQ(drive_->clear_faults(), Status::kOk);
  EXPECT_TRUE(eventually([&] { return !drive_->stats().bus_fault && sim_->motor(0).enabled; }));
  EXPECT_EQ(drive_->command({0.0, 0.0}), Status::kOk);
}

TEST_F(ModbusPty, bad_crc_replies_are_counted_and_fault_the_bus) {
  fault_after_failures(5);
  bring_up();
  sim_->set_link_fault(LinkFault::kBadCrc);
  ASSERT_TRUE(eventually([&] { return drive_->stats().bus_fault; }));
  EXPECT_GE(drive_->stats().crc_errors, 5U);
}

TEST_F(ModbusPty, garbage_bytes_fault_the_bus_and_never_move_a_motor) {
  fault_after_failures(5);  // half the replies fail: 5 in a row comes soon, 20 would take minutes
  bring_up();
  sim_->set_link_fault(LinkFault::kGarbage);
  // Half of all replies garbage (seeded), half correct and applied: commands
  // are 0, so no target other than 0 may ever reach the motors.
  for (int i = 0; i < 100; ++i) {
    (void)drive_->command({0.0, 0.0});
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(eventually([&] { return drive_->stats().bus_fault; }));
  const auto s = drive_->stats();
  EXPECT_GE(s.crc_errors + s.timeouts + s.other_errors, 5U);
  EXPECT_EQ(sim_->stats().max_abs_target_rpm, 0.0);
  EXPECT_EQ(sim_->motor(0).actual_rpm, 0.0);
  EXPECT_EQ(sim_->motor(1).actual_rpm, 0.0);
}

TEST_F(ModbusPty, drive_fault_word_stops_motors_and_clears_on_request) {
  bring_up();
  const WheelCommand go{rpm_to_rad_s(20.0), rpm_to_rad_s(20.0)};
  ASSERT_TRUE(command_until(go, [&] { return sim_->motor(0).actual_rpm > 15.0; }));
  sim_->set_drive_fault(1, 0x0004);  // right channel over-current
  ASSERT_TRUE(eventually([&] { return drive_->stats().drive_fault; }));
  EXPECT_EQ(drive_->command(go), Status::kDeviceFault);
  // Motors first: 0 rpm and the stop word on both channels.
  ASSERT_TRUE(eventually([&] { return sim_->motor(0).target_rpm == 0.0 && !sim_->motor(0).enabled; }));
  DriveFeedback fb;
  EXPECT_EQ(drive_->feedback(fb), Status::kDeviceFault);
  EXPECT_TRUE(fb.right.fault);
  EXPECT_EQ(fb.right.fault_code, 0x0004U);
  EXPECT_EQ(drive_->clear_faults(), Status::kOk);
  ASSERT_TRUE(eventually([&] { return !drive_->stats().drive_fault && sim_->motor(0).enabled; }));
  EXPECT_EQ(sim_->motor(1).fault_code, 0);
  // Clearing does not resume the old motion by itself.
  EXPECT_EQ(sim_->motor(0).target_rpm, 0.0);
  EXPECT_TRUE(command_until(go, [&] { return sim_->motor(0).target_rpm == 20.0; }));
}

TEST_F(ModbusPty, stalled_commander_gets_zero_rpm_after_command_timeout) {
  bring_up();
  ASSERT_TRUE(command_until({rpm_to_rad_s(10.0), 0.0}, [&] { return sim_->motor(0).target_rpm == 10.0; }));
  // No more command() calls: after command_timeout_ms (200 ms) the bus thread
  // sends 0 rpm on its own.
  EXPECT_TRUE(eventually([&] { return sim_->motor(0).target_rpm == 0.0; }));
}

TEST_F(ModbusPty, deactivate_leaves_the_motors_stopped_and_refuses_commands) {
  bring_up();
  ASSERT_TRUE(command_until({rpm_to_rad_s(10.0), rpm_to_rad_s(10.0)},
                            [&] { return sim_->motor(0).target_rpm == 10.0; }));
  EXPECT_EQ(drive_->deactivate(), Status::kOk);
  EXPECT_EQ(sim_->motor(0).target_rpm, 0.0);
  EXPECT_FALSE(sim_->motor(0).enabled);
  EXPECT_FALSE(sim_->motor(1).enabled);
  EXPECT_EQ(drive_->command({1.0, 1.0}), Status::kNotActive);
  EXPECT_EQ(drive_->deactivate(), Status::kOk);  // idempotent
}

TEST_F(ModbusPty, wrong_slave_id_fails_configure_with_a_clear_message) {
  params_.slave_id = 7;  // the simulator answers as slave 1
  ModbusDrive other(params_);
  EXPECT_EQ(other.configure(), Status::kTimeout);
  EXPECT_NE(other.last_error().find("slave 7"), std::string::npos) << other.last_error();
}

TEST_F(ModbusPty, exception_replies_are_counted_and_fault_the_bus) {
  fault_after_failures(5);
  bring_up();
  ASSERT_EQ(drive_->deactivate(), Status::kOk);
  // A register map the driver does not have: every feedback read gets an
  // ILLEGAL DATA ADDRESS exception from the slave.
  params_.registers.feedback_block = 0x3000;
  ModbusDrive wrong_map(params_);
  EXPECT_EQ(wrong_map.configure(), Status::kTimeout);
  EXPECT_GE(wrong_map.stats().exceptions, 5U);  // 5 attempts, each an exception
  EXPECT_EQ(wrong_map.stats().timeouts, 0U);
  EXPECT_TRUE(wrong_map.stats().bus_fault);
}

TEST(ModbusDriveOpen, missing_port_is_unavailable_with_the_path_in_the_message) {
  ModbusParams p;
  p.serial_port = "/dev/followd-no-such-tty";
  ModbusDrive d(p);
  EXPECT_EQ(d.configure(), Status::kUnavailable);
  EXPECT_NE(d.last_error().find("/dev/followd-no-such-tty"), std::string::npos) << d.last_error();
  EXPECT_EQ(d.activate(), Status::kNotActive);
}

TEST(ModbusSlaveSim, comm_loss_stops_the_motors_on_their_own) {
  ModbusParams p;
  p.response_timeout_ms = 50;  // shared test machine, as in the fixture
  p.max_consecutive_failures = 20;
  ModbusSlaveSimOptions o;
  o.bus = p;
  // Long enough that a master bus thread starved by load does not trip it
  // before the test cuts the link (the count below must stay 1).
  o.comm_timeout_ms = 500;
  ModbusSlaveSim sim(o);
  ASSERT_EQ(sim.start_on_pty(), Status::kOk) << sim.last_error();
  p.serial_port = sim.device_path();
  ModbusDrive drive(p);
  ASSERT_EQ(drive.configure(), Status::kOk) << drive.last_error();
  ASSERT_EQ(drive.activate(), Status::kOk) << drive.last_error();
  ASSERT_TRUE(eventually([&] {
    (void)drive.command({rpm_to_rad_s(10.0), 0.0});
    return sim.motor(0).actual_rpm > 5.0;
  }));
  sim.set_link_fault(LinkFault::kSilent);  // the master's requests no longer arrive
  EXPECT_TRUE(eventually([&] { return !sim.motor(0).enabled && sim.motor(0).actual_rpm < 1.0; }));
  EXPECT_EQ(sim.stats().comm_loss_stops, 1U);
}
