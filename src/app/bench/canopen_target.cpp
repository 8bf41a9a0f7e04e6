// SPDX-License-Identifier: Apache-2.0
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <thread>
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

std::unique_ptr<hal::can::Transport> open_socket(const std::string& ifname) {
  auto s = std::make_unique<hal::can::SocketCan>();
  std::string error;
  if (s->open(ifname, error) != hal::Status::kOk) throw std::runtime_error(error);
  return s;
}

/// The bench's own view of real drives: a second raw socket on the
/// interface, like a CAN analyser clipped onto the bench bus. It decodes the
/// drives' TPDO1 (statusword, velocity actual) independently of the master
/// under test, so "the wheels stopped" is judged from what the drives say on
/// the bus even while the master's reception is cut (bus silence) or after
/// it deactivated (final stop) -- never from the master's frozen feedback.
class TpdoWitness {
 public:
  TpdoWitness(const std::string& ifname, const hal::CanopenParams& p)
      : socket_(open_socket(ifname)), p_(p), thread_([this] { run(); }) {}
  ~TpdoWitness() {
    stop_.store(true);
    thread_.join();
  }
  TpdoWitness(const TpdoWitness&) = delete;
  TpdoWitness& operator=(const TpdoWitness&) = delete;

  /// Both wheels' latest reported speed (rad/s, master's sign convention),
  /// or nullopt when either drive sent no TPDO1 within `max_age`.
  std::optional<core::WheelCommand> wheel_speeds(core::Duration max_age) const {
    const std::lock_guard lock(mutex_);
    const auto now = core::MonotonicClock::now();
    for (const Seen& s : seen_)
      if (!s.any || now - s.stamp > max_age) return std::nullopt;
    const double scale = p_.velocity_counts_per_rad_s;
    const double l = seen_[0].velocity_counts / scale;
    const double r = seen_[1].velocity_counts / scale;
    return core::WheelCommand{p_.invert_left ? -l : l, p_.invert_right ? -r : r};
  }
  /// "left 'operation enabled', right 'fault'" (for the report).
  std::string states() const {
    const std::lock_guard lock(mutex_);
    std::string out = "drives on the bus:";
    const char* side[2] = {" left ", ", right "};
    for (std::size_t i = 0; i < 2; ++i) {
      out += side[i];
      out += seen_[i].any ? hal::canopen::to_string(hal::canopen::decode_statusword(seen_[i].statusword))
                          : std::string_view("never seen");
    }
    return out;
  }

 private:
  struct Seen {
    bool any = false;
    std::uint16_t statusword = 0;
    std::int32_t velocity_counts = 0;
    core::Timestamp stamp{};
  };
  void run() {
    const int ids[2] = {p_.left_node_id, p_.right_node_id};
    while (!stop_.load()) {
      hal::can::Frame f;
      if (socket_->receive(f, milliseconds(50)) != hal::Status::kOk) continue;
      for (std::size_t i = 0; i < 2; ++i) {
        // Same layout the master maps in configure_node(): statusword u16, velocity actual i32.
        if (f.error || f.rtr || f.extended || f.len != 6 ||
            f.id != hal::canopen::kTpdo1Base + static_cast<std::uint32_t>(ids[i]))
          continue;
        const std::lock_guard lock(mutex_);
        seen_[i] = {true, static_cast<std::uint16_t>(hal::canopen::get_le(&f.data[0], 2)),
                    static_cast<std::int32_t>(hal::canopen::get_le(&f.data[2], 4)), f.stamp};
      }
    }
  }

  std::unique_ptr<hal::can::Transport> socket_;
  const hal::CanopenParams p_;
  mutable std::mutex mutex_;
  Seen seen_[2];
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: starts after everything it uses
};

class CanopenTarget final : public BenchTarget {
 public:
  CanopenTarget(const hal::CanopenParams& p, const TargetOptions& o)
      : p_(p), fault_command_(o.fault_command) {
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
      } else {
        witness_ = std::make_unique<TpdoWitness>(o.can_interface, p);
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
  std::string last_error() const override {
    return drive_->last_error() + (witness_ ? "; " + witness_->states() : "");
  }

  Hook inject_drive_fault() override {
    if (left_sim_) {
      left_sim_->inject_fault(hal::canopen::kEmcyOverCurrent);
      return {};
    }
    if (fault_command_.empty())
      return Hook::unsupported(
          "real drives and no --fault-command: a drive fault cannot be injected from the bus");
    // Not the real-time path: the bench's own scenario thread.
    if (const int rc = std::system(fault_command_.c_str()); rc != 0)
      return Hook::failed("--fault-command '" + fault_command_ + "' exited with status " +
                          std::to_string(rc));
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
    return witness_->wheel_speeds(milliseconds(p_.feedback_stale_ms));  // real drives
  }

 private:
  hal::CanopenParams p_;
  std::string fault_command_;
  std::string where_;
  std::unique_ptr<hal::sim::CanBus> bus_;
  std::unique_ptr<hal::can::Transport> master_transport_;
  std::vector<std::unique_ptr<hal::can::Transport>> sim_transports_;
  std::unique_ptr<hal::sim::Cia402DriveSim> left_sim_;
  std::unique_ptr<hal::sim::Cia402DriveSim> right_sim_;
  std::unique_ptr<hal::sim::Cia402SimThread> sim_thread_;
  std::unique_ptr<hal::sim::CanBusGate> gate_;
  std::unique_ptr<hal::canopen::CanopenDrive> drive_;
  std::unique_ptr<TpdoWitness> witness_;  // exactly when there is no simulator
};

}  // namespace

std::unique_ptr<BenchTarget> make_canopen_target(const hal::CanopenParams& p, const TargetOptions& o) {
  return std::make_unique<CanopenTarget>(p, o);
}

}  // namespace followd::app::bench
