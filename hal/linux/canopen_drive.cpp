// SPDX-License-Identifier: Apache-2.0
#include "hal/linux/canopen_drive.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace followd::hal::canopen {

namespace {
using std::chrono::milliseconds;

std::int16_t loss_option(const std::string& action) {
  if (action == "fault") return 1;
  if (action == "disable_voltage") return 2;
  return 3;  // quick_stop
}

/// How often deactivate() repeats the quick stop while waiting for both
/// drives to confirm it: a few TPDO periods, so a lost frame costs little.
constexpr auto kStopResendPeriod = milliseconds(50);
/// Attempts (1 ms apart) to get the final disable-voltage frame accepted.
constexpr int kFinalSendAttempts = 20;

std::uint32_t saturate_u32(double v) {
  return static_cast<std::uint32_t>(std::clamp(std::lround(v), 1L, 0x7FFFFFFFL));
}
}  // namespace

CanopenDrive::CanopenDrive(can::Transport& bus, const CanopenParams& params)
    : bus_(bus), p_(params), sdo_(bus, milliseconds(params.sdo_timeout_ms)) {
  nodes_[0].id = static_cast<std::uint8_t>(p_.left_node_id);
  nodes_[0].sign = p_.invert_left ? -1.0 : 1.0;
  nodes_[1].id = static_cast<std::uint8_t>(p_.right_node_id);
  nodes_[1].sign = p_.invert_right ? -1.0 : 1.0;
}

CanopenDrive::~CanopenDrive() {
  if (active_.load()) (void)deactivate();
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void CanopenDrive::set_error(std::string text) {
  const std::lock_guard lock(mutex_);
  error_ = std::move(text);
}

std::string CanopenDrive::last_error() const {
  const std::lock_guard lock(mutex_);
  return error_;
}

CanopenDrive::Counters CanopenDrive::counters() const {
  const std::lock_guard lock(mutex_);
  return counters_;
}

std::int32_t CanopenDrive::to_counts(const Node& n, double rad_s) const {
  const double c = std::round(rad_s * p_.velocity_counts_per_rad_s * n.sign);
  constexpr double lim = std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(std::clamp(c, -lim, lim));
}

can::Frame CanopenDrive::rpdo_frame(const Node& n, std::uint16_t controlword, std::int32_t velocity_counts) {
  can::Frame f;
  f.id = kRpdo1Base + n.id;
  f.len = 6;
  put_le(&f.data[0], 2, controlword);
  put_le(&f.data[2], 4, static_cast<std::uint32_t>(velocity_counts));
  return f;
}

void CanopenDrive::send_rpdo(const Node& n, std::uint16_t controlword, std::int32_t velocity_counts) {
  (void)bus_.send(rpdo_frame(n, controlword, velocity_counts));  // a failed send shows up as stale feedback
}

// The last frame a drive gets from this master must arrive: a refused send
// (full transmit queue) is retried for a few milliseconds. Never on the
// servo's path, which must not block.
void CanopenDrive::send_until_sent(const Node& n, std::uint16_t controlword) {
  const can::Frame f = rpdo_frame(n, controlword, 0);
  for (int attempt = 0; attempt < kFinalSendAttempts; ++attempt) {
    if (bus_.send(f) == Status::kOk) return;
    std::this_thread::sleep_for(milliseconds(1));
  }
}

// Called with mutex_ held. Stops the motors before anything else.
void CanopenDrive::latch_fault(const char* reason, const Node* node) {
  for (const Node& n : nodes_) send_rpdo(n, cw::kQuickStop, 0);
  if (fault_.exchange(true)) return;  // keep the first reason
  char buf[160];
  if (node != nullptr)
    std::snprintf(buf, sizeof buf, "node %u: %s", unsigned{node->id}, reason);
  else
    std::snprintf(buf, sizeof buf, "%s", reason);
  error_ = buf;
  changed_.notify_all();
}

std::vector<core::RtReport> CanopenDrive::thread_reports() const {
  const std::lock_guard lock(mutex_);
  if (thread_report_.summary.empty()) return {};
  return {thread_report_};
}

void CanopenDrive::run() {
  core::ThreadSpec spec{"fl-canopen", core::SchedPolicy::kOther, 0, -1, 0.0};
  if (p_.bus_thread_priority > 0) {
    spec.policy = core::SchedPolicy::kFifo;
    spec.priority = p_.bus_thread_priority;
  }
  // A refusal is judged by the daemon (thread_reports()), not here.
  const core::RtReport rt = core::apply_to_current_thread(spec);
  {
    const std::lock_guard lock(mutex_);
    thread_report_ = rt;
  }
  const auto period = milliseconds(p_.master_heartbeat_ms);
  auto next_heartbeat = core::MonotonicClock::now();
  while (!stop_.load()) {
    auto now = core::MonotonicClock::now();
    if (now >= next_heartbeat) {
      (void)bus_.send(make_heartbeat(static_cast<std::uint8_t>(p_.master_node_id), NmtState::kOperational));
      next_heartbeat += period;
      if (next_heartbeat < now) next_heartbeat = now + period;  // skip forward, never burst
    }
    // Short waits keep supervision responsive between heartbeats.
    const auto wait = std::min<core::Duration>(next_heartbeat - now, milliseconds(2));
    can::Frame f;
    const Status s = bus_.receive(f, wait);
    if (s == Status::kOk) {
      if (!sdo_.on_frame(f)) dispatch(f);
    } else if (s == Status::kBusError) {
      const std::lock_guard lock(mutex_);
      if (configured_.load()) latch_fault("CAN transport failed", nullptr);
    }
    now = core::MonotonicClock::now();
    supervise(now);
  }
}

void CanopenDrive::dispatch(const can::Frame& f) {
  const std::lock_guard lock(mutex_);
  ++counters_.frames;
  if (f.error) {
    ++counters_.error_frames;
    constexpr std::uint32_t kBusOff = 0x40;  // CAN_ERR_BUSOFF
    if ((f.id & kBusOff) != 0) latch_fault("CAN bus-off", nullptr);
    return;
  }
  for (Node& n : nodes_) {
    if (f.id == kTpdo1Base + n.id) {
      if (f.len != 6 || f.rtr || f.extended) {
        ++counters_.ignored;
        return;
      }
      n.statusword = static_cast<std::uint16_t>(get_le(&f.data[0], 2));
      n.velocity_counts = static_cast<std::int32_t>(get_le(&f.data[2], 4));
      n.feedback_stamp = f.stamp;
      n.have_status = true;
      changed_.notify_all();
      const DriveState st = decode_statusword(n.statusword);
      if (configured_.load() && (st == DriveState::kFault || st == DriveState::kFaultReactionActive))
        latch_fault("drive reports fault (statusword)", &n);
      return;
    }
    if (f.id == kTpdo2Base + n.id) {
      if (f.len != 4 || f.rtr || f.extended) {
        ++counters_.ignored;
        return;
      }
      n.position_counts = static_cast<std::int32_t>(get_le(&f.data[0], 4));
      return;
    }
    if (f.id == kEmcyBase + n.id) {
      const auto e = parse_emcy(f);
      if (!e) {
        ++counters_.ignored;
        return;
      }
      ++counters_.emcy;
      n.emcy_code = e->error_code;
      if (e->error_code != kEmcyNoError) {
        char reason[96];
        std::snprintf(reason, sizeof reason, "EMCY 0x%04X (%s)", unsigned{e->error_code},
                      std::string(emcy_text(e->error_code)).c_str());
        latch_fault(reason, &n);
      }
      return;
    }
    if (f.id == kHeartbeatBase + n.id) {
      const auto hb = parse_heartbeat(f);
      if (!hb) {
        ++counters_.ignored;
        return;
      }
      if (hb->state == NmtState::kBootUp) {
        n.booted = true;
        if (active_.load()) latch_fault("drive rebooted", &n);
      }
      n.nmt = hb->state;
      n.heartbeat_stamp = f.stamp;
      changed_.notify_all();
      return;
    }
  }
}

void CanopenDrive::supervise(core::Timestamp now) {
  if (!configured_.load()) return;
  const std::lock_guard lock(mutex_);
  for (const Node& n : nodes_) {
    if (now - n.heartbeat_stamp > milliseconds(p_.drive_heartbeat_lost_ms)) {
      latch_fault("drive heartbeat lost", &n);
      return;
    }
    if (active_.load() && !stopping_.load() &&
        now - std::max(n.feedback_stamp, activated_at_) > milliseconds(p_.feedback_stale_ms)) {
      latch_fault("feedback stale (no TPDO in time)", &n);
      return;
    }
  }
}

Status CanopenDrive::sdo_write(const Node& n, std::uint16_t index, std::uint8_t sub, std::uint32_t v,
                               std::uint8_t size) {
  const Status s = sdo_.download(n.id, index, sub, v, size);
  if (s != Status::kOk) set_error("configure: " + sdo_.last_error());
  return s;
}

Status CanopenDrive::configure_node(const Node& n) {
  std::uint32_t device_type = 0;
  if (const Status s = sdo_.upload(n.id, obj::kDeviceType, 0, device_type); s != Status::kOk) {
    set_error("configure: " + sdo_.last_error());
    return s;
  }
  if ((device_type & 0xFFFF) != kDeviceProfile402) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "configure: node %u is not a CiA 402 drive (0x1000 = 0x%08X)",
                  unsigned{n.id}, device_type);
    set_error(buf);
    return Status::kInvalid;
  }
  const double v_scale = p_.velocity_counts_per_rad_s;
  const std::uint32_t accel = saturate_u32(p_.profile_acceleration_rad_s2 * v_scale);
  const std::uint32_t quick = saturate_u32(p_.quick_stop_deceleration_rad_s2 * v_scale);
  const auto tpdo_ms = static_cast<std::uint32_t>(p_.tpdo_period_ms);
  struct Write {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    std::uint8_t size;
  };
  // Order matters for PDOs (CiA 301): invalidate, clear the count, map,
  // set the count, make valid again.
  const Write writes[] = {
      {obj::kProducerHeartbeat, 0, static_cast<std::uint32_t>(p_.drive_heartbeat_ms), 2},
      {obj::kConsumerHeartbeat, 1,
       (static_cast<std::uint32_t>(p_.master_node_id) << 16) |
           static_cast<std::uint32_t>(p_.drive_heartbeat_timeout_ms),
       4},
      {obj::kAbortConnectionOption, 0, static_cast<std::uint16_t>(loss_option(p_.heartbeat_loss_action)), 2},
      {obj::kModesOfOperation, 0, static_cast<std::uint8_t>(kProfileVelocityMode), 1},
      {obj::kProfileAcceleration, 0, accel, 4},
      {obj::kProfileDeceleration, 0, accel, 4},
      {obj::kQuickStopDeceleration, 0, quick, 4},
      {obj::kRpdo1Comm, 1, kPdoCobIdInvalid | (kRpdo1Base + n.id), 4},
      {obj::kRpdo1Map, 0, 0, 1},
      {obj::kRpdo1Map, 1, pdo_map_entry(obj::kControlword, 0, 16), 4},
      {obj::kRpdo1Map, 2, pdo_map_entry(obj::kTargetVelocity, 0, 32), 4},
      {obj::kRpdo1Map, 0, 2, 1},
      {obj::kRpdo1Comm, 2, 255, 1},
      {obj::kRpdo1Comm, 1, kRpdo1Base + n.id, 4},
      {obj::kTpdo1Comm, 1, kPdoCobIdInvalid | (kTpdo1Base + n.id), 4},
      {obj::kTpdo1Map, 0, 0, 1},
      {obj::kTpdo1Map, 1, pdo_map_entry(obj::kStatusword, 0, 16), 4},
      {obj::kTpdo1Map, 2, pdo_map_entry(obj::kVelocityActual, 0, 32), 4},
      {obj::kTpdo1Map, 0, 2, 1},
      {obj::kTpdo1Comm, 2, 255, 1},
      {obj::kTpdo1Comm, 5, tpdo_ms, 2},
      {obj::kTpdo1Comm, 1, kTpdo1Base + n.id, 4},
      {obj::kTpdo2Comm, 1, kPdoCobIdInvalid | (kTpdo2Base + n.id), 4},
      {obj::kTpdo2Map, 0, 0, 1},
      {obj::kTpdo2Map, 1, pdo_map_entry(obj::kPositionActual, 0, 32), 4},
      {obj::kTpdo2Map, 0, 1, 1},
      {obj::kTpdo2Comm, 2, 255, 1},
      {obj::kTpdo2Comm, 5, tpdo_ms, 2},
      {obj::kTpdo2Comm, 1, kTpdo2Base + n.id, 4},
  };
  for (const Write& w : writes)
    if (const Status s = sdo_write(n, w.index, w.sub, w.value, w.size); s != Status::kOk) return s;
  std::uint32_t mode = 0;
  if (const Status s = sdo_.upload(n.id, obj::kModesDisplay, 0, mode); s != Status::kOk) {
    set_error("configure: " + sdo_.last_error());
    return s;
  }
  if (static_cast<std::int8_t>(mode) != kProfileVelocityMode) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "configure: node %u did not enter profile velocity mode (0x6061 = %d)",
                  unsigned{n.id}, int{static_cast<std::int8_t>(mode)});
    set_error(buf);
    return Status::kDeviceFault;
  }
  return Status::kOk;
}

template <class Pred>
Status CanopenDrive::wait_both(Pred pred, core::Duration timeout) {
  std::unique_lock lock(mutex_);
  const bool ok = changed_.wait_for(lock, timeout, [&] { return pred(nodes_[0]) && pred(nodes_[1]); });
  return ok ? Status::kOk : Status::kTimeout;
}

Status CanopenDrive::configure() {
  if (active_.load()) return Status::kOk;
  configured_.store(false);
  if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
  {
    const std::lock_guard lock(mutex_);
    for (Node& n : nodes_) n = Node{n.id, n.sign};
  }
  // A known starting point: communication objects back to their defaults.
  for (const Node& n : nodes_) (void)bus_.send(make_nmt(NmtCommand::kResetCommunication, n.id));
  const auto boot_wait = milliseconds(p_.state_change_timeout_ms);
  if (wait_both([](const Node& n) { return n.booted; }, boot_wait) != Status::kOk) {
    set_error(
        "configure: no boot-up from drive node(s) after NMT reset communication "
        "(not powered, wrong node id or bus?)");
    return Status::kUnavailable;
  }
  for (const Node& n : nodes_)
    if (const Status s = configure_node(n); s != Status::kOk) return s;
  for (const Node& n : nodes_) (void)bus_.send(make_nmt(NmtCommand::kStart, n.id));
  const Status s =
      wait_both([](const Node& n) { return n.have_status && n.nmt == NmtState::kOperational; },
                milliseconds(p_.state_change_timeout_ms) + milliseconds(2 * p_.drive_heartbeat_ms));
  if (s != Status::kOk) {
    set_error("configure: drives did not become operational with feedback after NMT start");
    return s;
  }
  fault_.store(false);
  configured_.store(true);
  return Status::kOk;
}

Status CanopenDrive::step_both(std::uint16_t controlword, DriveState target, const char* step) {
  for (const Node& n : nodes_) send_rpdo(n, controlword, 0);
  const Status s = wait_both([&](const Node& n) { return decode_statusword(n.statusword) == target; },
                             milliseconds(p_.state_change_timeout_ms));
  if (s != Status::kOk) {
    const std::lock_guard lock(mutex_);
    char buf[200];
    std::snprintf(buf, sizeof buf, "activate: %s: drives in '%s' / '%s', expected '%s'", step,
                  std::string(to_string(decode_statusword(nodes_[0].statusword))).c_str(),
                  std::string(to_string(decode_statusword(nodes_[1].statusword))).c_str(),
                  std::string(to_string(target)).c_str());
    error_ = buf;
  }
  return s;
}

Status CanopenDrive::activate() {
  if (!configured_.load()) return Status::kNotActive;
  if (fault_.load()) return Status::kDeviceFault;
  if (active_.load()) return Status::kOk;
  {
    const std::lock_guard lock(mutex_);
    for (const Node& n : nodes_) {
      if (decode_statusword(n.statusword) == DriveState::kFault) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "activate: node %u is in fault (EMCY 0x%04X): clear faults first",
                      unsigned{n.id}, unsigned{n.emcy_code});
        error_ = buf;
        return Status::kDeviceFault;
      }
    }
  }
  for (const Node& n : nodes_) (void)bus_.send(make_nmt(NmtCommand::kStart, n.id));
  stopping_.store(false);
  if (Status s = step_both(cw::kShutdown, DriveState::kReadyToSwitchOn, "shutdown (0x06)"); s != Status::kOk)
    return s;
  if (Status s = step_both(cw::kSwitchOn, DriveState::kSwitchedOn, "switch on (0x07)"); s != Status::kOk)
    return s;
  if (Status s = step_both(cw::kEnableOperation, DriveState::kOperationEnabled, "enable operation (0x0F)");
      s != Status::kOk)
    return s;
  if (fault_.load()) return Status::kDeviceFault;
  {
    const std::lock_guard lock(mutex_);
    activated_at_ = core::MonotonicClock::now();
  }
  active_.store(true);
  return Status::kOk;
}

Status CanopenDrive::deactivate() {
  if (!configured_.load()) return Status::kOk;
  stopping_.store(true);
  active_.store(false);
  // Quick stop ramps both wheels down (drive's 0x6085), after which the
  // drive goes to "switch on disabled" by itself (quick stop option 2). A
  // stop frame can be lost (a full transmit queue refuses it; a loaded
  // kernel test saw a drive that never received one), so it is repeated
  // until both drives confirm it or the state-change time-out ends.
  const auto confirmed = [](const Node& n) {
    const DriveState st = decode_statusword(n.statusword);
    return st == DriveState::kSwitchOnDisabled || st == DriveState::kFault;
  };
  const auto deadline = core::MonotonicClock::now() + milliseconds(p_.state_change_timeout_ms);
  Status s = Status::kTimeout;
  for (;;) {
    for (const Node& n : nodes_) send_rpdo(n, cw::kQuickStop, 0);
    const auto left = deadline - core::MonotonicClock::now();
    if (left <= core::Duration::zero()) break;
    s = wait_both(confirmed, std::min<core::Duration>(left, kStopResendPeriod));
    if (s == Status::kOk) break;
  }
  for (const Node& n : nodes_) send_until_sent(n, cw::kDisableVoltage);
  if (s != Status::kOk) set_error("deactivate: drives did not finish the quick stop in time");
  return s;
}

Status CanopenDrive::command(const core::WheelCommand& cmd) {
  if (fault_.load()) return Status::kDeviceFault;
  if (!active_.load()) return Status::kNotActive;
  if (!std::isfinite(cmd.left_rad_s) || !std::isfinite(cmd.right_rad_s)) return Status::kInvalid;
  send_rpdo(nodes_[0], cw::kEnableOperation, to_counts(nodes_[0], cmd.left_rad_s));
  send_rpdo(nodes_[1], cw::kEnableOperation, to_counts(nodes_[1], cmd.right_rad_s));
  return Status::kOk;
}

Status CanopenDrive::feedback(DriveFeedback& out) {
  const std::lock_guard lock(mutex_);
  WheelState* wheels[2] = {&out.left, &out.right};
  bool fresh = true;
  for (std::size_t i = 0; i < 2; ++i) {
    const Node& n = nodes_[i];
    const DriveState st = decode_statusword(n.statusword);
    wheels[i]->velocity_rad_s = n.sign * n.velocity_counts / p_.velocity_counts_per_rad_s;
    wheels[i]->position_rad = n.sign * n.position_counts / p_.position_counts_per_rad;
    wheels[i]->fault = st == DriveState::kFault || st == DriveState::kFaultReactionActive || n.emcy_code != 0;
    wheels[i]->fault_code = n.emcy_code;
    fresh = fresh && n.have_status && n.feedback_stamp > activated_at_;
  }
  out.stamp = std::min(nodes_[0].feedback_stamp, nodes_[1].feedback_stamp);
  if (fault_.load()) return Status::kDeviceFault;
  if (!active_.load()) return Status::kNotActive;
  if (!fresh) return Status::kNoData;
  if (core::MonotonicClock::now() - out.stamp > milliseconds(p_.feedback_stale_ms)) return Status::kTimeout;
  return Status::kOk;
}

Status CanopenDrive::clear_faults() {
  if (!configured_.load()) return Status::kNotActive;
  active_.store(false);
  for (const Node& n : nodes_) (void)bus_.send(make_nmt(NmtCommand::kStart, n.id));
  // Fault reset acts on the rising edge of controlword bit 7, and only in
  // Fault: let a running fault reaction (braking ramp) finish first.
  (void)wait_both(
      [](const Node& n) { return decode_statusword(n.statusword) != DriveState::kFaultReactionActive; },
      milliseconds(p_.state_change_timeout_ms));
  for (const Node& n : nodes_) send_rpdo(n, cw::kDisableVoltage, 0);
  for (const Node& n : nodes_) send_rpdo(n, cw::kFaultReset, 0);
  const Status s = wait_both(
      [](const Node& n) {
        const DriveState st = decode_statusword(n.statusword);
        return st != DriveState::kFault && st != DriveState::kFaultReactionActive;
      },
      milliseconds(p_.state_change_timeout_ms));
  if (s != Status::kOk) {
    set_error("clear_faults: a drive stays in fault after fault reset");
    return Status::kDeviceFault;
  }
  const std::lock_guard lock(mutex_);
  for (Node& n : nodes_) n.emcy_code = 0;
  fault_.store(false);
  error_.clear();
  return Status::kOk;
}

}  // namespace followd::hal::canopen
