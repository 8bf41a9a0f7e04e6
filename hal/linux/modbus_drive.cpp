// SPDX-License-Identifier: Apache-2.0
#include "hal/linux/modbus_drive.hpp"

#include <pthread.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include <modbus/modbus.h>

#include "core/time.hpp"

namespace followd::hal::modbus {

namespace {

std::uint32_t pack(TargetRegisters t) { return (static_cast<std::uint32_t>(t.left) << 16U) | t.right; }
TargetRegisters unpack(std::uint32_t v) {
  return {static_cast<std::uint16_t>(v >> 16U), static_cast<std::uint16_t>(v & 0xFFFFU)};
}

void sleep_until_ns(std::int64_t deadline_ns) {
  timespec ts{static_cast<time_t>(deadline_ns / 1'000'000'000),
              static_cast<long>(deadline_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

ModbusDrive::ModbusDrive(const ModbusParams& p) : params_(p) {}

ModbusDrive::~ModbusDrive() {
  (void)deactivate();
  if (ctx_ != nullptr) {
    modbus_close(ctx_);
    modbus_free(ctx_);
  }
}

void ModbusDrive::set_error(std::string message) {
  const std::lock_guard lock(error_mutex_);
  error_ = std::move(message);
}

std::string ModbusDrive::last_error() const {
  const std::lock_guard lock(error_mutex_);
  return error_;
}

ModbusDriveStats ModbusDrive::stats() const {
  ModbusDriveStats s;
  s.transactions = transactions_.load();
  s.timeouts = timeouts_.load();
  s.crc_errors = crc_errors_.load();
  s.exceptions = exceptions_.load();
  s.other_errors = other_errors_.load();
  s.consecutive_failures = consecutive_failures_.load();
  s.bus_fault = bus_fault_.load();
  s.drive_fault = drive_fault_.load();
  return s;
}

int ModbusDrive::response_timeout_ms() const {
  if (ctx_ == nullptr) return -1;
  std::uint32_t sec = 0;
  std::uint32_t usec = 0;
  if (modbus_get_response_timeout(ctx_, &sec, &usec) != 0) return -1;
  return static_cast<int>(sec * 1000U + usec / 1000U);
}

ModbusDrive::Io ModbusDrive::record(int rc) {
  if (rc >= 0) {
    transactions_.fetch_add(1, std::memory_order_relaxed);
    consecutive_failures_.store(0, std::memory_order_relaxed);
    return Io::kOk;
  }
  const int err = errno;
  if (err == ETIMEDOUT) {
    timeouts_.fetch_add(1, std::memory_order_relaxed);
  } else if (err == EMBBADCRC) {
    crc_errors_.fetch_add(1, std::memory_order_relaxed);
  } else if (err > MODBUS_ENOBASE && err < EMBXGTAR + 1) {
    exceptions_.fetch_add(1, std::memory_order_relaxed);
  } else {
    other_errors_.fetch_add(1, std::memory_order_relaxed);
  }
  // A failed reply may leave bytes in the line; drop them so the next reply
  // is not parsed from the middle of this one.
  modbus_flush(ctx_);
  const auto failures = consecutive_failures_.fetch_add(1, std::memory_order_relaxed) + 1;
  if (failures >= static_cast<std::uint32_t>(params_.max_consecutive_failures) && !bus_fault_.load()) {
    // The reason first: whoever sees the fault (stats(), command()) must find
    // it in last_error() (a test under load read the fault before the reason).
    set_error("modbus " + params_.serial_port + ": " + std::to_string(failures) +
              " failed transactions in a row, last: " + modbus_strerror(err));
    bus_fault_.store(true);
  }
  return Io::kFailed;
}

ModbusDrive::Io ModbusDrive::write_register(int address, int value) {
  return record(modbus_write_register(ctx_, address, static_cast<std::uint16_t>(value)));
}

ModbusDrive::Io ModbusDrive::write_targets(TargetRegisters t) {
  const std::uint16_t regs[2] = {t.left, t.right};
  return record(modbus_write_registers(ctx_, params_.registers.target_rpm_left, 2, regs));
}

ModbusDrive::Io ModbusDrive::read_feedback() {
  FeedbackBlock regs{};
  const int rc =
      modbus_read_registers(ctx_, params_.registers.feedback_block, kFeedbackRegisterCount, regs.data());
  if (record(rc) != Io::kOk) return Io::kFailed;
  if (rc != static_cast<int>(kFeedbackRegisterCount)) {
    other_errors_.fetch_add(1, std::memory_order_relaxed);
    return Io::kFailed;
  }
  DriveFeedback fb;
  decode_feedback(regs, params_, fb);
  const std::int64_t stamp = core::to_ns(core::MonotonicClock::now());
  fb_seq_.fetch_add(1, std::memory_order_acq_rel);  // odd: writing
  fb_vel_[0].store(fb.left.velocity_rad_s, std::memory_order_relaxed);
  fb_vel_[1].store(fb.right.velocity_rad_s, std::memory_order_relaxed);
  fb_pos_[0].store(fb.left.position_rad, std::memory_order_relaxed);
  fb_pos_[1].store(fb.right.position_rad, std::memory_order_relaxed);
  fb_fault_[0].store(fb.left.fault_code, std::memory_order_relaxed);
  fb_fault_[1].store(fb.right.fault_code, std::memory_order_relaxed);
  fb_stamp_ns_.store(stamp, std::memory_order_relaxed);
  fb_seq_.fetch_add(1, std::memory_order_release);  // even: done
  fb_valid_.store(true, std::memory_order_release);
  if ((fb.left.fault || fb.right.fault) && !drive_fault_.load()) {
    set_error("modbus " + params_.serial_port + ": driver fault code left " +
              std::to_string(fb.left.fault_code) + " right " + std::to_string(fb.right.fault_code));
    drive_fault_.store(true);  // after the reason, as the bus fault
  }
  return Io::kOk;
}

Status ModbusDrive::configure() {
  if (active_.load()) return Status::kOk;
  if (ctx_ != nullptr) {
    modbus_close(ctx_);
    modbus_free(ctx_);
  }
  ctx_ = modbus_new_rtu(params_.serial_port.c_str(), params_.baud,
                        params_.parity.empty() ? 'N' : params_.parity[0], 8, 1);
  if (ctx_ == nullptr) {
    set_error("modbus: cannot create an RTU context for " + params_.serial_port + ": " +
              modbus_strerror(errno));
    return Status::kInvalid;
  }
  modbus_set_slave(ctx_, params_.slave_id);
  // libmodbus waits 500 ms for a reply by default: far longer than a servo
  // cycle. The byte time-out (gap inside a reply) gets the same bound so a
  // truncated reply fails as fast as a missing one.
  const auto timeout_us = static_cast<std::uint32_t>(params_.response_timeout_ms) * 1000U;
  modbus_set_response_timeout(ctx_, timeout_us / 1'000'000U, timeout_us % 1'000'000U);
  modbus_set_byte_timeout(ctx_, timeout_us / 1'000'000U, timeout_us % 1'000'000U);
  if (modbus_connect(ctx_) != 0) {
    set_error("modbus: cannot open " + params_.serial_port + ": " + modbus_strerror(errno));
    modbus_free(ctx_);
    ctx_ = nullptr;
    return Status::kUnavailable;
  }
  modbus_flush(ctx_);
  consecutive_failures_.store(0);
  bus_fault_.store(false);
  // One probe read: a wrong port, baud or slave id fails here, not in motion.
  if (with_retries([&] { return read_feedback(); }) != Io::kOk) {
    set_error("modbus " + params_.serial_port + ": slave " + std::to_string(params_.slave_id) +
              " does not answer the feedback read: " + modbus_strerror(errno));
    return Status::kTimeout;
  }
  consecutive_failures_.store(0);
  return Status::kOk;
}

template <class Fn>
ModbusDrive::Io ModbusDrive::with_retries(Fn&& transaction) {
  // Start-up steps get the same tolerance as the bus cycle: one lost reply
  // is not yet a fault, max_consecutive_failures in a row are.
  for (int attempt = 0; attempt < params_.max_consecutive_failures; ++attempt) {
    if (transaction() == Io::kOk) return Io::kOk;
  }
  return Io::kFailed;
}

Status ModbusDrive::enable_sequence() {
  const auto& r = params_.registers;
  if (with_retries([&] { return write_register(r.control_mode, r.mode_velocity); }) != Io::kOk ||
      with_retries([&] {
        return write_targets({0, 0});
      }) != Io::kOk ||
      with_retries([&] { return write_register(r.control_word, r.cmd_enable); }) != Io::kOk) {
    set_error("modbus " + params_.serial_port + ": enable sequence failed: " + modbus_strerror(errno));
    return Status::kBusError;
  }
  return Status::kOk;
}

Status ModbusDrive::activate() {
  if (ctx_ == nullptr) return Status::kNotActive;
  if (active_.load()) return Status::kOk;
  if (with_retries([&] { return read_feedback(); }) != Io::kOk) {
    set_error("modbus " + params_.serial_port +
              ": feedback read before enabling failed: " + modbus_strerror(errno));
    return Status::kBusError;
  }
  if (drive_fault_.load()) return Status::kDeviceFault;
  if (Status s = enable_sequence(); s != Status::kOk) return s;
  targets_.store(0);
  command_stamp_ns_.store(core::to_ns(core::MonotonicClock::now()));
  fb_valid_.store(false);
  stop_acknowledged_ = false;
  active_.store(true);
  running_.store(true);
  bus_thread_ = std::thread([this] { bus_loop(); });
  return Status::kOk;
}

Status ModbusDrive::deactivate() {
  running_.store(false);
  if (bus_thread_.joinable()) bus_thread_.join();
  const bool was_active = active_.exchange(false);
  if (!was_active || ctx_ == nullptr) return Status::kOk;
  // Safe state: 0 rpm, then the stop word. Both attempted even if one fails.
  const bool zero_ok = write_targets({0, 0}) == Io::kOk;
  const bool stop_ok = write_register(params_.registers.control_word, params_.registers.cmd_stop) == Io::kOk;
  return zero_ok && stop_ok ? Status::kOk : Status::kBusError;
}

Status ModbusDrive::command(const core::WheelCommand& cmd) {
  if (!active_.load(std::memory_order_acquire)) return Status::kNotActive;
  if (drive_fault_.load(std::memory_order_relaxed)) return Status::kDeviceFault;
  if (bus_fault_.load(std::memory_order_relaxed)) return Status::kBusError;
  targets_.store(pack(encode_targets(cmd, params_)), std::memory_order_relaxed);
  command_stamp_ns_.store(core::to_ns(core::MonotonicClock::now()), std::memory_order_release);
  return Status::kOk;
}

Status ModbusDrive::feedback(DriveFeedback& out) {
  if (!fb_valid_.load(std::memory_order_acquire)) return Status::kNoData;
  std::uint32_t before = 0;
  do {
    before = fb_seq_.load(std::memory_order_acquire);
    out.left.velocity_rad_s = fb_vel_[0].load(std::memory_order_relaxed);
    out.right.velocity_rad_s = fb_vel_[1].load(std::memory_order_relaxed);
    out.left.position_rad = fb_pos_[0].load(std::memory_order_relaxed);
    out.right.position_rad = fb_pos_[1].load(std::memory_order_relaxed);
    out.left.fault_code = fb_fault_[0].load(std::memory_order_relaxed);
    out.right.fault_code = fb_fault_[1].load(std::memory_order_relaxed);
    out.stamp = core::from_ns(fb_stamp_ns_.load(std::memory_order_relaxed));
    std::atomic_thread_fence(std::memory_order_acquire);
  } while ((before & 1U) != 0 || before != fb_seq_.load(std::memory_order_relaxed));
  out.left.fault = out.left.fault_code != 0;
  out.right.fault = out.right.fault_code != 0;
  if (bus_fault_.load(std::memory_order_relaxed)) return Status::kBusError;
  if (drive_fault_.load(std::memory_order_relaxed)) return Status::kDeviceFault;
  return Status::kOk;
}

Status ModbusDrive::do_clear_faults() {
  // With retries like the enable sequence: a clear runs right after a fault,
  // when a late reply or a time-out is likeliest, and a clear lost to one
  // failed transaction would skip the re-enable and leave the driver
  // disabled (by its own communication-loss stop) with no fault reported.
  if (with_retries([&] {
        return write_register(params_.registers.control_word, params_.registers.cmd_clear_fault);
      }) != Io::kOk) {
    return Status::kBusError;
  }
  consecutive_failures_.store(0);
  bus_fault_.store(false);
  drive_fault_.store(false);
  if (with_retries([&] { return read_feedback(); }) != Io::kOk) return Status::kBusError;
  if (drive_fault_.load()) return Status::kDeviceFault;  // the fault is still there
  return Status::kOk;
}

Status ModbusDrive::clear_faults() {
  if (ctx_ == nullptr) return Status::kNotActive;
  if (!active_.load()) return do_clear_faults();
  targets_.store(0);  // never resume the pre-fault motion by surprise
  clear_requested_.store(true);
  return Status::kOk;
}

void ModbusDrive::latch_stop() {
  // Motors first: 0 rpm, then the stop word; repeated each cycle until both
  // are acknowledged.
  if (stop_acknowledged_) return;
  const bool zero_ok = write_targets({0, 0}) == Io::kOk;
  const bool stop_ok = write_register(params_.registers.control_word, params_.registers.cmd_stop) == Io::kOk;
  stop_acknowledged_ = zero_ok && stop_ok;
}

void ModbusDrive::bus_cycle() {
  if (clear_requested_.exchange(false)) {
    stop_acknowledged_ = false;
    if (do_clear_faults() == Status::kOk) (void)enable_sequence();
  }
  if (bus_fault_.load() || drive_fault_.load()) {
    latch_stop();
    (void)read_feedback();  // keep the fault words and link state visible
    return;
  }
  const std::int64_t now_ns = core::to_ns(core::MonotonicClock::now());
  const bool stale = now_ns - command_stamp_ns_.load(std::memory_order_acquire) >
                     std::int64_t{params_.command_timeout_ms} * 1'000'000;
  (void)write_targets(stale ? TargetRegisters{} : unpack(targets_.load(std::memory_order_relaxed)));
  if (read_feedback() == Io::kOk && drive_fault_.load()) latch_stop();
}

void ModbusDrive::bus_loop() {
  pthread_setname_np(pthread_self(), "fl-modbus");
  const std::int64_t period_ns = std::int64_t{params_.cycle_ms} * 1'000'000;
  std::int64_t next_ns = core::to_ns(core::MonotonicClock::now());
  while (running_.load()) {
    bus_cycle();
    next_ns += period_ns;
    const std::int64_t now_ns = core::to_ns(core::MonotonicClock::now());
    if (next_ns < now_ns) next_ns = now_ns;  // overrun (e.g. time-outs): skip, do not burst
    sleep_until_ns(next_ns);
  }
}

}  // namespace followd::hal::modbus
