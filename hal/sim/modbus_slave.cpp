// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/modbus_slave.hpp"

#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

#include <modbus/modbus.h>

#include "hal/modbus_registers.hpp"

namespace followd::hal::sim {

namespace {
constexpr int kPollMs = 5;           // how often the serve loop steps dynamics when idle
constexpr int kRtuHeaderLength = 1;  // slave address byte before the function code

std::uint16_t be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((static_cast<unsigned>(p[0]) << 8U) | p[1]);
}
}  // namespace

ModbusSlaveSim::ModbusSlaveSim(ModbusSlaveSimOptions options) : opt_(std::move(options)), rng_(opt_.seed) {}

ModbusSlaveSim::~ModbusSlaveSim() { stop(); }

std::string ModbusSlaveSim::last_error() const {
  const std::lock_guard lock(mutex_);
  return error_;
}

Status ModbusSlaveSim::start_on_pty(const std::string& link_path) {
  if (running_.load()) return Status::kOk;
  int master = -1;
  int slave = -1;
  char name[256] = {};
  termios raw{};
  cfmakeraw(&raw);
  if (openpty(&master, &slave, name, &raw, nullptr) != 0) {
    const std::lock_guard lock(mutex_);
    error_ = std::string("modbus sim: openpty failed: ") + std::strerror(errno);
    return Status::kUnavailable;
  }
  pty_slave_fd_ = slave;
  device_path_ = name;
  if (!link_path.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::is_symlink(link_path, ec)) fs::remove(link_path, ec);
    fs::create_symlink(device_path_, link_path, ec);
    if (ec) {
      close(master);
      close(slave);
      pty_slave_fd_ = -1;
      const std::lock_guard lock(mutex_);
      error_ = "modbus sim: cannot link " + link_path + " -> " + device_path_ + ": " + ec.message();
      return Status::kUnavailable;
    }
    link_path_ = link_path;
  }
  return start(master, false);
}

Status ModbusSlaveSim::start_on_device(const std::string& path) {
  if (running_.load()) return Status::kOk;
  device_path_ = path;
  return start(-1, true);
}

Status ModbusSlaveSim::start(int fd, bool owns_connection) {
  const auto& p = opt_.bus;
  const auto& r = p.registers;
  ctx_ = modbus_new_rtu(device_path_.c_str(), p.baud, p.parity.empty() ? 'N' : p.parity[0], 8, 1);
  if (ctx_ == nullptr) return Status::kInvalid;
  modbus_set_slave(ctx_, p.slave_id);
  owns_connection_ = owns_connection;
  if (owns_connection) {
    if (modbus_connect(ctx_) != 0) {
      const std::lock_guard lock(mutex_);
      error_ = "modbus sim: cannot open " + device_path_ + ": " + modbus_strerror(errno);
      modbus_free(ctx_);
      ctx_ = nullptr;
      return Status::kUnavailable;
    }
    fd_ = modbus_get_socket(ctx_);
  } else {
    // The pty master has no path to open: hand libmodbus the descriptor.
    fd_ = fd;
    modbus_set_socket(ctx_, fd_);
  }
  // Inside a request the gap between bytes is tiny; 20 ms is generous.
  modbus_set_byte_timeout(ctx_, 0, 20'000);

  const int lo = std::min({r.control_mode, r.control_word, r.target_rpm_left, r.feedback_block});
  const int hi = std::max({r.control_mode, r.control_word, r.target_rpm_left + 1,
                           r.feedback_block + static_cast<int>(modbus::kFeedbackRegisterCount) - 1});
  register_base_ = lo;
  map_ = modbus_mapping_new_start_address(0, 0, 0, 0, static_cast<unsigned>(lo),
                                          static_cast<unsigned>(hi - lo + 1), 0, 0);
  if (map_ == nullptr) {
    stop();
    return Status::kInvalid;
  }
  {
    const std::lock_guard lock(mutex_);
    last_step_ = last_request_ = core::MonotonicClock::now();
    publish_feedback();
  }
  running_.store(true);
  thread_ = std::thread([this] { serve(); });
  return Status::kOk;
}

void ModbusSlaveSim::stop() {
  running_.store(false);
  if (thread_.joinable()) thread_.join();
  if (ctx_ != nullptr) {
    if (owns_connection_) {
      modbus_close(ctx_);
    } else {
      modbus_set_socket(ctx_, -1);  // we close the pty ourselves, without libmodbus's termios restore
    }
    modbus_free(ctx_);
    ctx_ = nullptr;
  }
  if (!owns_connection_ && fd_ >= 0) close(fd_);
  fd_ = -1;
  if (pty_slave_fd_ >= 0) close(pty_slave_fd_);
  pty_slave_fd_ = -1;
  if (map_ != nullptr) modbus_mapping_free(map_);
  map_ = nullptr;
  if (!link_path_.empty()) {
    std::error_code ec;
    std::filesystem::remove(link_path_, ec);
    link_path_.clear();
  }
}

int ModbusSlaveSim::reg(int address) const { return map_->tab_registers[address - register_base_]; }
void ModbusSlaveSim::set_reg(int address, std::uint16_t value) {
  map_->tab_registers[address - register_base_] = value;
}

void ModbusSlaveSim::set_link_fault(LinkFault fault) {
  const std::lock_guard lock(mutex_);
  link_fault_ = fault;
}

void ModbusSlaveSim::set_drive_fault(std::size_t wheel, std::uint16_t code) {
  const std::lock_guard lock(mutex_);
  if (wheel > 1) return;
  motors_[wheel].fault_code = code;
  if (code != 0) {
    for (auto& m : motors_) m.enabled = false;  // the driver disables both channels
  }
}

SimMotorState ModbusSlaveSim::motor(std::size_t wheel) const {
  const std::lock_guard lock(mutex_);
  return motors_[std::min<std::size_t>(wheel, 1)];
}

ModbusSlaveSimStats ModbusSlaveSim::stats() const {
  const std::lock_guard lock(mutex_);
  return stats_;
}

int ModbusSlaveSim::control_mode() const {
  const std::lock_guard lock(mutex_);
  return map_ ? reg(opt_.bus.registers.control_mode) : -1;
}

void ModbusSlaveSim::step_dynamics(core::Timestamp now) {
  const double dt = core::to_seconds(now - last_step_);
  last_step_ = now;
  if (dt <= 0.0) return;
  if (opt_.comm_timeout_ms > 0 && now - last_request_ > std::chrono::milliseconds(opt_.comm_timeout_ms) &&
      (motors_[0].enabled || motors_[1].enabled)) {
    for (auto& m : motors_) m.enabled = false;
    ++stats_.comm_loss_stops;
  }
  const double alpha = 1.0 - std::exp(-dt / std::max(opt_.motor_time_constant_s, 1e-6));
  for (auto& m : motors_) {
    const double goal = m.enabled && m.fault_code == 0 ? m.target_rpm : 0.0;
    m.actual_rpm += (goal - m.actual_rpm) * alpha;
    m.position_counts += m.actual_rpm / 60.0 * opt_.bus.counts_per_rev * dt;
  }
}

void ModbusSlaveSim::publish_feedback() {
  auto put = [&](modbus::FeedbackRegister i, std::uint16_t value) {
    set_reg(opt_.bus.registers.feedback_block + static_cast<int>(i), value);
  };
  auto speed_reg = [&](double rpm) {
    const double counts = std::clamp(std::round(rpm / opt_.bus.actual_rpm_per_count), -32768.0, 32767.0);
    return modbus::to_register(static_cast<std::int16_t>(counts));
  };
  auto position = [&](double counts) {
    // Wraps like the driver's 32-bit counter.
    return static_cast<std::uint32_t>(static_cast<std::int64_t>(std::llround(counts)));
  };
  const std::uint32_t pl = position(motors_[0].position_counts);
  const std::uint32_t pr = position(motors_[1].position_counts);
  put(modbus::kFaultLeft, motors_[0].fault_code);
  put(modbus::kFaultRight, motors_[1].fault_code);
  put(modbus::kPositionLeftHigh, static_cast<std::uint16_t>(pl >> 16U));
  put(modbus::kPositionLeftLow, static_cast<std::uint16_t>(pl & 0xFFFFU));
  put(modbus::kPositionRightHigh, static_cast<std::uint16_t>(pr >> 16U));
  put(modbus::kPositionRightLow, static_cast<std::uint16_t>(pr & 0xFFFFU));
  put(modbus::kSpeedLeft, speed_reg(motors_[0].actual_rpm));
  put(modbus::kSpeedRight, speed_reg(motors_[1].actual_rpm));
}

void ModbusSlaveSim::apply_control_word(int value) {
  const auto& r = opt_.bus.registers;
  if (value == r.cmd_clear_fault) {
    for (auto& m : motors_) m.fault_code = 0;
  } else if (value == r.cmd_stop) {
    for (auto& m : motors_) {
      m.enabled = false;
      m.target_rpm = 0.0;
    }
  } else if (value == r.cmd_enable) {
    const bool ok =
        reg(r.control_mode) == r.mode_velocity && motors_[0].fault_code == 0 && motors_[1].fault_code == 0;
    for (auto& m : motors_) m.enabled = ok;
  }
}

void ModbusSlaveSim::apply_writes(const std::uint8_t* q) {
  const auto& r = opt_.bus.registers;
  const int function = q[kRtuHeaderLength];
  const int address = be16(q + kRtuHeaderLength + 1);
  const int count = function == MODBUS_FC_WRITE_SINGLE_REGISTER      ? 1
                    : function == MODBUS_FC_WRITE_MULTIPLE_REGISTERS ? be16(q + kRtuHeaderLength + 3)
                                                                     : 0;
  auto touched = [&](int a) { return a >= address && a < address + count; };
  if (touched(r.control_word)) apply_control_word(reg(r.control_word));
  if (touched(r.target_rpm_left) || touched(r.target_rpm_left + 1)) {
    for (int i = 0; i < 2; ++i) {
      auto& m = motors_[static_cast<std::size_t>(i)];
      // A faulted drive ignores targets; a disabled one stores them but its
      // motors stay at rest until enabled (step_dynamics).
      m.target_rpm =
          m.fault_code == 0 ? modbus::to_signed(static_cast<std::uint16_t>(reg(r.target_rpm_left + i))) : 0.0;
      stats_.max_abs_target_rpm = std::max(stats_.max_abs_target_rpm, std::abs(m.target_rpm));
    }
  }
}

void ModbusSlaveSim::send_corrupted(const std::uint8_t* q) {
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> out;
  if (link_fault_ == LinkFault::kGarbage) {
    std::uniform_int_distribution<int> length(1, 24);
    out.resize(static_cast<std::size_t>(length(rng_)));
    for (auto& b : out) b = static_cast<std::uint8_t>(byte(rng_));
  } else {
    // Right slave id, function and length, so the master reads a whole frame
    // and rejects it on the CRC alone.
    const int function = q[kRtuHeaderLength];
    out.push_back(q[0]);
    out.push_back(static_cast<std::uint8_t>(function));
    if (function == MODBUS_FC_READ_HOLDING_REGISTERS) {
      const int count = be16(q + kRtuHeaderLength + 3);
      out.push_back(static_cast<std::uint8_t>(2 * count));
      for (int i = 0; i < 2 * count; ++i) out.push_back(static_cast<std::uint8_t>(byte(rng_)));
    } else {
      for (int i = 0; i < 4; ++i) out.push_back(q[kRtuHeaderLength + 1 + i]);  // echo address, value/count
    }
    // A CRC that cannot be right: the real one with a bit flipped is not
    // known here, so use two random bytes and retry in the 1/65536 case
    // where they happen to match (libmodbus would then accept the frame).
    out.push_back(static_cast<std::uint8_t>(byte(rng_)));
    out.push_back(static_cast<std::uint8_t>(byte(rng_)));
  }
  ++stats_.corrupted;
  const ssize_t written = write(fd_, out.data(), out.size());
  (void)written;
}

void ModbusSlaveSim::handle(const std::uint8_t* q, int length) {
  (void)length;
  ++stats_.requests;
  if (link_fault_ == LinkFault::kSilent) {
    ++stats_.ignored;
    return;
  }
  last_request_ = core::MonotonicClock::now();
  if (link_fault_ != LinkFault::kNone &&
      std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < opt_.garbage_probability) {
    send_corrupted(q);
    return;
  }
  publish_feedback();
  if (modbus_reply(ctx_, q, length, map_) >= 0) ++stats_.replies;
  apply_writes(q);
}

void ModbusSlaveSim::serve() {
  std::vector<std::uint8_t> request(MODBUS_RTU_MAX_ADU_LENGTH);
  while (running_.load()) {
    pollfd pfd{fd_, POLLIN, 0};
    const int ready = poll(&pfd, 1, kPollMs);
    const std::lock_guard lock(mutex_);
    step_dynamics(core::MonotonicClock::now());
    if (ready <= 0 || (pfd.revents & POLLIN) == 0) continue;
    // libmodbus checks CRC and slave id; 0 = not for us, -1 = bad frame
    // (already flushed by libmodbus): either way nothing to answer.
    const int rc = modbus_receive(ctx_, request.data());
    if (rc > 0) handle(request.data(), rc);
  }
}

}  // namespace followd::hal::sim
