// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "app/bench/bench_target.hpp"
#include "hal/linux/modbus_drive.hpp"
#include "hal/sim/modbus_slave.hpp"

namespace followd::app::bench {

namespace {

using std::chrono::milliseconds;

// The simulated driver's communication-loss protection: what stops the
// wheels when the master (or the line) goes quiet.
constexpr int kSimCommTimeoutMs = 300;

class ModbusTarget final : public BenchTarget {
 public:
  ModbusTarget(const hal::ModbusParams& p, const TargetOptions& o) : p_(p) {
    if (o.simulate) {
      hal::sim::ModbusSlaveSimOptions so;
      so.bus = p;
      so.comm_timeout_ms = kSimCommTimeoutMs;
      sim_ = std::make_unique<hal::sim::ModbusSlaveSim>(so);
      if (sim_->start_on_pty(o.serial_path) != hal::Status::kOk)
        throw std::runtime_error("modbus simulator: " + sim_->last_error());
      p_.serial_port = sim_->device_path();
    } else {
      if (o.serial_path.empty()) throw std::runtime_error("--drive modbus needs --serial PATH");
      p_.serial_port = o.serial_path;
    }
    drive_ = std::make_unique<hal::modbus::ModbusDrive>(p_);
  }
  ~ModbusTarget() override {
    drive_.reset();  // stop the motors while the simulator still answers
    if (sim_) sim_->stop();
  }

  hal::Drive& drive() override { return *drive_; }
  std::string backend() const override {
    return "modbus (" + p_.serial_port + (sim_ ? ", simulated driver on a pty)" : ")");
  }
  std::string last_error() const override { return drive_->last_error(); }

  Hook inject_drive_fault() override {
    if (!sim_) return Hook::unsupported("real driver: a drive fault cannot be injected from the bus");
    sim_->set_drive_fault(0, 0x0001);
    return {};
  }
  Hook set_bus_silence(bool on) override {
    if (!sim_) return Hook::unsupported("real driver: the line cannot be silenced from here");
    sim_->set_link_fault(on ? hal::sim::LinkFault::kSilent : hal::sim::LinkFault::kNone);
    if (!on) sim_->set_drive_fault(0, 0);
    return {};
  }
  Hook set_master_stopped(bool on) override { return set_bus_silence(on); }
  std::string master_stopped_method() const override {
    return "simulated driver stops answering and hearing requests (libmodbus master cannot be frozen "
           "from outside); the driver's communication-loss time-out must stop the wheels";
  }

  core::Duration master_loss_stop_bound(double) const override {
    return milliseconds(kSimCommTimeoutMs + 800);  // + 5 motor time constants + scheduling
  }
  core::Duration silence_detect_bound() const override {
    return milliseconds(p_.max_consecutive_failures * (p_.response_timeout_ms + p_.cycle_ms) + 300);
  }
  core::Duration fault_stop_bound(double) const override { return milliseconds(2 * p_.cycle_ms + 800); }

  std::optional<core::WheelCommand> wheel_speeds() override {
    constexpr double kRadSPerRpm = 2.0 * std::numbers::pi / 60.0;
    if (sim_) {
      const double l = sim_->motor(0).actual_rpm * kRadSPerRpm;
      const double r = sim_->motor(1).actual_rpm * kRadSPerRpm;
      return core::WheelCommand{p_.invert_left ? -l : l, p_.invert_right ? -r : r};
    }
    hal::DriveFeedback fb;
    const hal::Status s = drive_->feedback(fb);
    if (s == hal::Status::kNoData || s == hal::Status::kNotActive) return std::nullopt;
    return core::WheelCommand{fb.left.velocity_rad_s, fb.right.velocity_rad_s};
  }

 private:
  hal::ModbusParams p_;
  std::unique_ptr<hal::sim::ModbusSlaveSim> sim_;
  std::unique_ptr<hal::modbus::ModbusDrive> drive_;
};

}  // namespace

std::unique_ptr<BenchTarget> make_modbus_target(const hal::ModbusParams& p, const TargetOptions& o) {
  return std::make_unique<ModbusTarget>(p, o);
}

}  // namespace followd::app::bench
