// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <stdexcept>
#include <vector>

#include "app/bench/bench_target.hpp"
#include "hal/linux/can_socket.hpp"
#include "hal/linux/canopen_drive.hpp"
#include "hal/sim/can_bus.hpp"
#include "hal/sim/can_bus_gate.hpp"
#include "hal/sim/cia402_drive_sim.hpp"

namespace followd::app::bench {

namespace {

using std::chrono::milliseconds;

class CanopenTarget final : public BenchTarget {
 public:
  CanopenTarget(const hal::CanopenParams& p, const TargetOptions& o) : p_(p) {
    const bool real_iface =
        !o.can_interface.empty() && hal::can::SocketCan::interface_exists(o.can_interface);
    if (!o.simulate && !real_iface)
      throw std::runtime_error("CAN interface '" + o.can_interface +
                               "' does not exist (use --simulate "
                               "for simulated drives on the in-memory bus)");
    if (real_iface) {
      master_transport_ = open_socket(o.can_interface);
      if (o.simulate) {
        for (int i = 0; i < 2; ++i) sim_transports_.push_back(open_socket(o.can_interface));
      }
      where_ = "SocketCAN " + o.can_interface;
    } else {
      bus_ = std::make_unique<hal::sim::CanBus>();
      master_transport_ = bus_->attach();
      for (int i = 0; i < 2; ++i) sim_transports_.push_back(bus_->attach());
      where_ = "in-memory bus";
    }
    if (o.simulate) {
      left_sim_ = std::make_unique<hal::sim::Cia402DriveSim>(*sim_transports_[0],
                                                             static_cast<std::uint8_t>(p.left_node_id));
      right_sim_ = std::make_unique<hal::sim::Cia402DriveSim>(*sim_transports_[1],
                                                              static_cast<std::uint8_t>(p.right_node_id));
      sim_thread_ = std::make_unique<hal::sim::Cia402SimThread>(
          std::vector<hal::sim::Cia402DriveSim*>{left_sim_.get(), right_sim_.get()}, milliseconds(1));
    }
    gate_ = std::make_unique<hal::sim::CanBusGate>(*master_transport_);
    drive_ = std::make_unique<hal::canopen::CanopenDrive>(*gate_, p);
  }
  ~CanopenTarget() override {
    drive_.reset();  // stops the motors while the simulated drives still run
    sim_thread_.reset();
  }

  hal::Drive& drive() override { return *drive_; }
  std::string backend() const override {
    return "canopen (" + where_ + (left_sim_ ? ", simulated drives)" : ")");
  }
  std::string last_error() const override { return drive_->last_error(); }

  Hook inject_drive_fault() override {
    if (!left_sim_) return Hook::unsupported("real drives: a drive fault cannot be injected from the bus");
    left_sim_->inject_fault(hal::canopen::kEmcyOverCurrent);
    return {};
  }
  Hook set_bus_silence(bool on) override {
    gate_->cut_receive(on);
    return {};
  }
  Hook set_master_stopped(bool on) override {
    gate_->cut_transmit(on);
    return {};
  }
  std::string master_stopped_method() const override {
    return "master transmit cut (no heartbeat, no RPDO); drives react per 0x1016/0x6007";
  }

  core::Duration master_loss_stop_bound(double speed) const override {
    // Consumer time-out, then the quick-stop ramp, plus one heartbeat period
    // of phase and 200 ms for thread scheduling on a loaded machine.
    return milliseconds(p_.drive_heartbeat_timeout_ms + p_.master_heartbeat_ms + 200) +
           core::from_seconds(std::abs(speed) / p_.quick_stop_deceleration_rad_s2);
  }
  core::Duration silence_detect_bound() const override { return milliseconds(p_.feedback_stale_ms + 200); }
  core::Duration fault_stop_bound(double speed) const override {
    return milliseconds(2 * p_.tpdo_period_ms + 200) +
           core::from_seconds(std::abs(speed) / p_.quick_stop_deceleration_rad_s2);
  }

  std::optional<core::WheelCommand> wheel_speeds() override {
    if (left_sim_) {
      const double l = left_sim_->snapshot().velocity_counts_s / p_.velocity_counts_per_rad_s;
      const double r = right_sim_->snapshot().velocity_counts_s / p_.velocity_counts_per_rad_s;
      return core::WheelCommand{p_.invert_left ? -l : l, p_.invert_right ? -r : r};
    }
    hal::DriveFeedback fb;
    const hal::Status s = drive_->feedback(fb);
    if (s == hal::Status::kNoData || s == hal::Status::kNotActive) return std::nullopt;
    return core::WheelCommand{fb.left.velocity_rad_s, fb.right.velocity_rad_s};
  }

 private:
  static std::unique_ptr<hal::can::Transport> open_socket(const std::string& ifname) {
    auto s = std::make_unique<hal::can::SocketCan>();
    std::string error;
    if (s->open(ifname, error) != hal::Status::kOk) throw std::runtime_error(error);
    return s;
  }

  hal::CanopenParams p_;
  std::string where_;
  std::unique_ptr<hal::sim::CanBus> bus_;
  std::unique_ptr<hal::can::Transport> master_transport_;
  std::vector<std::unique_ptr<hal::can::Transport>> sim_transports_;
  std::unique_ptr<hal::sim::Cia402DriveSim> left_sim_;
  std::unique_ptr<hal::sim::Cia402DriveSim> right_sim_;
  std::unique_ptr<hal::sim::Cia402SimThread> sim_thread_;
  std::unique_ptr<hal::sim::CanBusGate> gate_;
  std::unique_ptr<hal::canopen::CanopenDrive> drive_;
};

}  // namespace

std::unique_ptr<BenchTarget> make_canopen_target(const hal::CanopenParams& p, const TargetOptions& o) {
  return std::make_unique<CanopenTarget>(p, o);
}

}  // namespace followd::app::bench
