// SPDX-License-Identifier: Apache-2.0
#include "hal/sim/cia402_drive_sim.hpp"

#include <pthread.h>

#include <algorithm>
#include <cmath>

#include "hal/clock.hpp"

namespace followd::hal::sim {

using namespace canopen;

namespace {
constexpr std::uint8_t kMaxMapped = 4;
std::int32_t as_i32(std::uint32_t v) { return static_cast<std::int32_t>(v); }
std::uint32_t from_i32(std::int32_t v) { return static_cast<std::uint32_t>(v); }
std::int32_t sign_extend(std::uint32_t v, std::uint8_t size) {
  if (size >= 4) return as_i32(v);
  const std::uint32_t sign = 1U << (8 * size - 1);
  return as_i32((v ^ sign) - sign);
}
}  // namespace

Cia402DriveSim::Cia402DriveSim(can::Transport& bus, std::uint8_t node_id) : bus_(bus), node_(node_id) {
  rpdos_ = {{obj::kRpdo1Comm, obj::kRpdo1Map, {}}};
  tpdos_ = {{obj::kTpdo1Comm, obj::kTpdo1Map, {}}, {obj::kTpdo2Comm, obj::kTpdo2Map, {}}};
  reset_dictionary(false);
}

// The dictionary subset with its power-on values (CiA 301 / 402 defaults:
// predefined connection set COB-IDs, TPDO2 invalid, no heartbeats).
void Cia402DriveSim::reset_dictionary(bool communication_only) {
  const std::uint32_t n = node_;
  std::vector<Entry> comm = {
      {obj::kDeviceType, 0, 4, false, false, 0x00020000U | kDeviceProfile402},
      {obj::kErrorRegister, 0, 1, false, false, 0},
      {obj::kConsumerHeartbeat, 0, 1, false, false, 1},
      {obj::kConsumerHeartbeat, 1, 4, true, false, 0},
      {obj::kProducerHeartbeat, 0, 2, true, false, 0},
      {0x1018, 0, 1, false, false, 1},
      {0x1018, 1, 4, false, false, 0x464F4C44},  // vendor id "FOLD": a simulator
      {obj::kRpdo1Comm, 1, 4, true, false, kRpdo1Base + n},
      {obj::kRpdo1Comm, 2, 1, true, false, 255},
      {obj::kRpdo1Map, 0, 1, true, false, 2},
      {obj::kRpdo1Map, 1, 4, true, false, pdo_map_entry(obj::kControlword, 0, 16)},
      {obj::kRpdo1Map, 2, 4, true, false, pdo_map_entry(obj::kTargetVelocity, 0, 32)},
      {obj::kRpdo1Map, 3, 4, true, false, 0},
      {obj::kRpdo1Map, 4, 4, true, false, 0},
      {obj::kTpdo1Comm, 1, 4, true, false, kTpdo1Base + n},
      {obj::kTpdo1Comm, 2, 1, true, false, 255},
      {obj::kTpdo1Comm, 5, 2, true, false, 0},
      {obj::kTpdo1Map, 0, 1, true, false, 1},
      {obj::kTpdo1Map, 1, 4, true, false, pdo_map_entry(obj::kStatusword, 0, 16)},
      {obj::kTpdo1Map, 2, 4, true, false, 0},
      {obj::kTpdo1Map, 3, 4, true, false, 0},
      {obj::kTpdo1Map, 4, 4, true, false, 0},
      {obj::kTpdo2Comm, 1, 4, true, false, kPdoCobIdInvalid | (kTpdo2Base + n)},
      {obj::kTpdo2Comm, 2, 1, true, false, 255},
      {obj::kTpdo2Comm, 5, 2, true, false, 0},
      {obj::kTpdo2Map, 0, 1, true, false, 0},
      {obj::kTpdo2Map, 1, 4, true, false, 0},
      {obj::kTpdo2Map, 2, 4, true, false, 0},
      {obj::kTpdo2Map, 3, 4, true, false, 0},
      {obj::kTpdo2Map, 4, 4, true, false, 0},
  };
  std::vector<Entry> app = {
      {obj::kAbortConnectionOption, 0, 2, true, false, 1},
      {obj::kErrorCode, 0, 2, false, true, 0},
      {obj::kControlword, 0, 2, true, true, 0},
      {obj::kStatusword, 0, 2, false, true, 0},
      {obj::kModesOfOperation, 0, 1, true, true, 0},
      {obj::kModesDisplay, 0, 1, false, true, 0},
      {obj::kPositionActual, 0, 4, false, true, 0},
      {obj::kVelocityActual, 0, 4, false, true, 0},
      {obj::kProfileAcceleration, 0, 4, true, false, 10000},
      {obj::kProfileDeceleration, 0, 4, true, false, 10000},
      {obj::kQuickStopDeceleration, 0, 4, true, false, 40000},
      {obj::kTargetVelocity, 0, 4, true, true, 0},
  };
  if (communication_only) {
    for (const Entry& e : comm) set_od(e.index, e.sub, e.value);
    return;
  }
  dict_ = std::move(comm);
  dict_.insert(dict_.end(), app.begin(), app.end());
}

Cia402DriveSim::Entry* Cia402DriveSim::find(std::uint16_t index, std::uint8_t sub) {
  for (Entry& e : dict_)
    if (e.index == index && e.sub == sub) return &e;
  return nullptr;
}

std::uint32_t Cia402DriveSim::od(std::uint16_t index, std::uint8_t sub) {
  const Entry* e = find(index, sub);
  return e != nullptr ? e->value : 0;
}

void Cia402DriveSim::set_od(std::uint16_t index, std::uint8_t sub, std::uint32_t v) {
  if (Entry* e = find(index, sub)) e->value = v;
}

void Cia402DriveSim::send(const can::Frame& f) { (void)bus_.send(f); }

void Cia402DriveSim::emcy(std::uint16_t code) {
  Emergency e;
  e.node = node_;
  e.error_code = code;
  // Error register (0x1001): bit 0 generic, bit 1 current, bit 4 communication.
  std::uint8_t reg = 0;
  if (code != kEmcyNoError) reg |= 0x01;
  if ((code >> 12) == 0x2) reg |= 0x02;
  if ((code >> 12) == 0x8) reg |= 0x10;
  e.error_register = reg;
  set_od(obj::kErrorRegister, 0, reg);
  send(make_emcy(e));
  ++emcy_sent_;
}

void Cia402DriveSim::inject_fault(std::uint16_t emcy_code) { pending_fault_.store(emcy_code); }

Cia402DriveSim::Snapshot Cia402DriveSim::snapshot() const {
  const std::lock_guard lock(mutex_);
  return {state_, nmt_, velocity_, position_, error_code_, heartbeat_losses_, emcy_sent_, malformed_};
}

void Cia402DriveSim::boot(core::Timestamp now) {
  nmt_ = NmtState::kPreOperational;
  send(make_heartbeat(node_, NmtState::kBootUp));
  next_heartbeat_ = now;
  consumer_last_.reset();
  for (Pdo& p : tpdos_) p.next_tx = now;
}

void Cia402DriveSim::poll(core::Timestamp now) {
  const std::lock_guard lock(mutex_);
  if (!last_poll_) {
    state_ = DriveState::kSwitchOnDisabled;  // self-test done: transition 1
    boot(now);
    last_poll_ = now;
  }
  // Bounded: a flooded bus must not starve this drive's own transmissions
  // (TPDO, heartbeat), as it would not on a real drive. A qemu run saw the
  // bench's 500 Hz commands to two nodes keep an unbounded drain busy for
  // the whole feedback time-out, and the master rightly faulted on stale
  // feedback. Frames left over wait in the socket for the next poll.
  constexpr int kMaxFramesPerPoll = 16;
  can::Frame f;
  for (int i = 0; i < kMaxFramesPerPoll && bus_.receive(f, core::Duration::zero()) == Status::kOk; ++i)
    handle(f, now);
  if (const std::uint16_t code = pending_fault_.exchange(0); code != 0) enter_fault(code);
  advance(now);
  publish();

  const auto hb_ms = od(obj::kProducerHeartbeat, 0);
  if (hb_ms > 0 && now >= next_heartbeat_) {
    send(make_heartbeat(node_, nmt_));
    next_heartbeat_ = now + std::chrono::milliseconds(hb_ms);
  }
  if (nmt_ == NmtState::kOperational) {
    for (Pdo& p : tpdos_) {
      const auto period_ms = od(p.comm, 5);
      if ((od(p.comm, 1) & kPdoCobIdInvalid) != 0 || period_ms == 0 || now < p.next_tx) continue;
      send_tpdo(p);
      p.next_tx = now + std::chrono::milliseconds(period_ms);
    }
  }
}

void Cia402DriveSim::handle(const can::Frame& f, core::Timestamp now) {
  if (f.error || f.rtr || f.extended) return;
  if (f.id == kNmtCobId) {
    const auto req = parse_nmt(f);
    if (!req) {
      ++malformed_;
      return;
    }
    if (req->node == 0 || req->node == node_) handle_nmt(req->command, now);
    return;
  }
  if (nmt_ == NmtState::kStopped) return;  // only NMT (and our heartbeat) while stopped
  if (f.id == kSdoRxBase + node_) {
    const auto m = parse_sdo(f, false);
    if (!m) {
      // Well-formed length but a transfer we do not serve (segmented, block).
      if (f.len == 8) {
        SdoMessage abort{SdoKind::kAbort, static_cast<std::uint16_t>(get_le(&f.data[1], 2)), f.data[3],
                         kSdoCommandInvalid, 4};
        send(make_sdo(node_, abort, true));
      }
      ++malformed_;
      return;
    }
    handle_sdo(*m);
    return;
  }
  const std::uint32_t consumer = od(obj::kConsumerHeartbeat, 1);
  const auto producer = static_cast<std::uint8_t>((consumer >> 16) & 0x7F);
  if (producer != 0 && f.id == kHeartbeatBase + producer) {
    if (parse_heartbeat(f)) consumer_last_ = now;
    return;
  }
  if (nmt_ == NmtState::kOperational && f.id == (od(obj::kRpdo1Comm, 1) & 0x7FF) &&
      (od(obj::kRpdo1Comm, 1) & kPdoCobIdInvalid) == 0)
    handle_rpdo(f);
}

void Cia402DriveSim::handle_nmt(NmtCommand c, core::Timestamp now) {
  const bool leaving_operational = nmt_ == NmtState::kOperational && c != NmtCommand::kStart;
  if (leaving_operational && state_ == DriveState::kOperationEnabled)
    state_ = DriveState::kQuickStopActive;  // no more PDOs: stop rather than hold the last target
  switch (c) {
    case NmtCommand::kStart:
      nmt_ = NmtState::kOperational;
      break;
    case NmtCommand::kStop:
      nmt_ = NmtState::kStopped;
      break;
    case NmtCommand::kEnterPreOperational:
      nmt_ = NmtState::kPreOperational;
      break;
    case NmtCommand::kResetNode:
      reset_dictionary(false);
      state_ = DriveState::kSwitchOnDisabled;
      velocity_ = 0.0;
      error_code_ = 0;
      last_cw_ = 0;
      boot(now);
      break;
    case NmtCommand::kResetCommunication:
      reset_dictionary(true);
      boot(now);
      break;
  }
}

void Cia402DriveSim::handle_sdo(const SdoMessage& m) {
  SdoMessage r{SdoKind::kAbort, m.index, m.subindex, 0, 4};
  if (m.kind == SdoKind::kUploadRequest) {
    publish();
    const Entry* e = find(m.index, m.subindex);
    if (e == nullptr) {
      r.value = find(m.index, 0) != nullptr || find(m.index, 1) != nullptr ? kSdoNoSubindex : kSdoNoObject;
    } else {
      r.kind = SdoKind::kUploadResponse;
      r.value = e->value;
      r.size = e->size;
    }
  } else if (m.kind == SdoKind::kDownloadRequest) {
    r.value = write_object(m.index, m.subindex, m.value, m.size);
    if (r.value == 0) r.kind = SdoKind::kDownloadResponse;
  } else {
    return;  // an abort from the client or a stray response: nothing to answer
  }
  send(make_sdo(node_, r, true));
}

// Returns 0 or the SDO abort code.
std::uint32_t Cia402DriveSim::write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t v,
                                           std::uint8_t size) {
  Entry* e = find(index, sub);
  if (e == nullptr)
    return find(index, 0) != nullptr || find(index, 1) != nullptr ? kSdoNoSubindex : kSdoNoObject;
  if (!e->writable) return kSdoReadOnly;
  if (size != 0 && size != e->size) return kSdoLengthMismatch;
  if (e->size < 4) v &= (1U << (8 * e->size)) - 1;

  for (const auto& list : {rpdos_, tpdos_}) {
    for (const Pdo& p : list) {
      if (index == p.comm && sub == 1) {
        // CiA 301: the COB-ID may only change while the PDO is invalid.
        const bool valid_now = (e->value & kPdoCobIdInvalid) == 0;
        const bool stays_valid = (v & kPdoCobIdInvalid) == 0;
        if (valid_now && stays_valid && (v & 0x7FF) != (e->value & 0x7FF)) return kSdoValueRange;
        if ((v & 0x7FF) == 0) return kSdoValueRange;
      }
      if (index == p.map) {
        // Mapping changes only while sub 0 is 0 and the PDO invalid; sub 0
        // is then checked against the entries (CiA 301 7.5.2.36).
        if ((od(p.comm, 1) & kPdoCobIdInvalid) == 0) return kSdoDeviceState;
        if (sub == 0) {
          if (v > kMaxMapped) return kSdoValueRange;
          if (const std::uint32_t abort = check_mapping(p, static_cast<std::uint8_t>(v)); abort != 0)
            return abort;
        } else if (od(p.map, 0) != 0) {
          return kSdoDeviceState;
        }
      }
    }
  }
  if (index == obj::kAbortConnectionOption && sign_extend(v, 2) > 3) return kSdoValueRange;
  if (index == obj::kModesOfOperation && sign_extend(v, 1) != 0 && sign_extend(v, 1) != kProfileVelocityMode)
    return kSdoValueRange;  // only profile velocity is simulated
  e->value = v;
  if (index == obj::kControlword) apply_controlword(static_cast<std::uint16_t>(v));
  if (index == obj::kModesOfOperation) set_od(obj::kModesDisplay, 0, v);
  return 0;
}

std::uint32_t Cia402DriveSim::check_mapping(const Pdo& pdo, std::uint8_t count) {
  unsigned bits = 0;
  for (std::uint8_t i = 1; i <= count; ++i) {
    const std::uint32_t m = od(pdo.map, i);
    const auto index = static_cast<std::uint16_t>(m >> 16);
    const auto sub = static_cast<std::uint8_t>((m >> 8) & 0xFF);
    const Entry* e = find(index, sub);
    if (e == nullptr || !e->mappable || (m & 0xFF) != 8U * e->size) return kSdoNotMappable;
    bits += m & 0xFF;
  }
  return bits > 64 ? kSdoPdoTooLong : 0;
}

void Cia402DriveSim::handle_rpdo(const can::Frame& f) {
  const Pdo& p = rpdos_.front();
  const auto count = static_cast<std::uint8_t>(od(p.map, 0));
  std::size_t offset = 0;
  for (std::uint8_t i = 1; i <= count; ++i) offset += (od(p.map, i) & 0xFF) / 8;
  if (f.len < offset) {
    emcy(0x8210);  // PDO not processed due to length error
    ++malformed_;
    return;
  }
  offset = 0;
  for (std::uint8_t i = 1; i <= count; ++i) {
    const std::uint32_t m = od(p.map, i);
    const auto bytes = static_cast<std::uint8_t>((m & 0xFF) / 8);
    (void)write_object(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>((m >> 8) & 0xFF),
                       get_le(&f.data[offset], bytes), bytes);
    offset += bytes;
  }
}

void Cia402DriveSim::send_tpdo(const Pdo& p) {
  can::Frame f;
  f.id = od(p.comm, 1) & 0x7FF;
  const auto count = static_cast<std::uint8_t>(od(p.map, 0));
  std::size_t offset = 0;
  for (std::uint8_t i = 1; i <= count; ++i) {
    const std::uint32_t m = od(p.map, i);
    const std::size_t bytes = (m & 0xFF) / 8;
    if (offset + bytes > 8) break;
    put_le(&f.data[offset], bytes,
           od(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>((m >> 8) & 0xFF)));
    offset += bytes;
  }
  f.len = static_cast<std::uint8_t>(offset);
  send(f);
}

// CiA 402 device control (figure 10, table 30). Commands only act in the
// states that have the matching transition; anything else is ignored.
void Cia402DriveSim::apply_controlword(std::uint16_t cw) {
  const bool reset_edge = (cw & cw::kFaultReset) != 0 && (last_cw_ & cw::kFaultReset) == 0;
  last_cw_ = cw;
  if (state_ == DriveState::kFault) {
    if (reset_edge) {  // transition 15
      error_code_ = 0;
      set_od(obj::kErrorCode, 0, 0);
      emcy(kEmcyNoError);
      state_ = DriveState::kSwitchOnDisabled;
    }
    return;
  }
  if (state_ == DriveState::kFaultReactionActive || state_ == DriveState::kNotReadyToSwitchOn) return;
  const bool disable_voltage = (cw & 0x02) == 0;
  const bool quick_stop = (cw & 0x06) == 0x02;
  const bool shutdown = (cw & 0x87) == 0x06;
  const bool switch_on = (cw & 0x8F) == 0x07;
  const bool enable = (cw & 0x8F) == 0x0F;
  switch (state_) {
    case DriveState::kSwitchOnDisabled:
      if (shutdown) state_ = DriveState::kReadyToSwitchOn;  // 2
      break;
    case DriveState::kReadyToSwitchOn:
      if (switch_on)
        state_ = DriveState::kSwitchedOn;  // 3
      else if (disable_voltage || quick_stop)
        state_ = DriveState::kSwitchOnDisabled;  // 7
      break;
    case DriveState::kSwitchedOn:
      if (enable)
        state_ = DriveState::kOperationEnabled;  // 4
      else if (shutdown)
        state_ = DriveState::kReadyToSwitchOn;  // 6
      else if (disable_voltage || quick_stop)
        state_ = DriveState::kSwitchOnDisabled;  // 10
      break;
    case DriveState::kOperationEnabled:
      if (quick_stop)
        state_ = DriveState::kQuickStopActive;  // 11
      else if (disable_voltage)
        state_ = DriveState::kSwitchOnDisabled;  // 9: coasts
      else if (shutdown)
        state_ = DriveState::kReadyToSwitchOn;  // 8
      else if (switch_on)
        state_ = DriveState::kSwitchedOn;  // 5
      break;
    case DriveState::kQuickStopActive:
      if (disable_voltage) state_ = DriveState::kSwitchOnDisabled;  // 12
      break;
    default:
      break;
  }
}

void Cia402DriveSim::enter_fault(std::uint16_t code) {
  error_code_ = code;
  set_od(obj::kErrorCode, 0, code);
  emcy(code);
  const bool moving = state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive;
  state_ = moving ? DriveState::kFaultReactionActive : DriveState::kFault;  // 13
}

void Cia402DriveSim::advance(core::Timestamp now) {
  const double dt = std::clamp(core::to_seconds(now - *last_poll_), 0.0, 0.1);
  last_poll_ = now;

  // Heartbeat consumer: a silent master triggers the 0x6007 reaction once,
  // and monitoring re-arms with the next heartbeat (CiA 301 7.2.8.3.2.2).
  const std::uint32_t consumer = od(obj::kConsumerHeartbeat, 1);
  const auto timeout_ms = consumer & 0xFFFF;
  if (consumer_last_ && timeout_ms != 0 && now - *consumer_last_ > std::chrono::milliseconds(timeout_ms)) {
    consumer_last_.reset();
    ++heartbeat_losses_;
    emcy(kEmcyHeartbeat);
    const std::int32_t option = sign_extend(od(obj::kAbortConnectionOption, 0), 2);
    const bool powered = state_ == DriveState::kOperationEnabled || state_ == DriveState::kSwitchedOn ||
                         state_ == DriveState::kReadyToSwitchOn;
    if (option == 1 && powered) {
      error_code_ = kEmcyHeartbeat;
      set_od(obj::kErrorCode, 0, kEmcyHeartbeat);
      state_ =
          state_ == DriveState::kOperationEnabled ? DriveState::kFaultReactionActive : DriveState::kFault;
    } else if (option == 2 && powered) {
      state_ = DriveState::kSwitchOnDisabled;
    } else if (option == 3 && state_ == DriveState::kOperationEnabled) {
      state_ = DriveState::kQuickStopActive;
    }
  }

  const bool velocity_mode = sign_extend(od(obj::kModesOfOperation, 0), 1) == kProfileVelocityMode;
  double target = 0.0;
  double rate = static_cast<double>(od(obj::kProfileDeceleration, 0));
  switch (state_) {
    case DriveState::kOperationEnabled:
      target = velocity_mode ? static_cast<double>(as_i32(od(obj::kTargetVelocity, 0))) : 0.0;
      // Speeding up (same sign, larger magnitude) uses the acceleration.
      if (std::abs(target) > std::abs(velocity_) && target * velocity_ >= 0.0)
        rate = static_cast<double>(od(obj::kProfileAcceleration, 0));
      break;
    case DriveState::kQuickStopActive:
    case DriveState::kFaultReactionActive:
      rate = static_cast<double>(od(obj::kQuickStopDeceleration, 0));
      break;
    default:
      break;  // unpowered: the wheel coasts down at the profile deceleration
  }
  const double step = rate * dt;
  velocity_ =
      std::abs(target - velocity_) <= step ? target : velocity_ + std::copysign(step, target - velocity_);
  position_ += velocity_ * dt;

  if (velocity_ == 0.0 && state_ == DriveState::kQuickStopActive) state_ = DriveState::kSwitchOnDisabled;
  if (velocity_ == 0.0 && state_ == DriveState::kFaultReactionActive) state_ = DriveState::kFault;  // 14
}

void Cia402DriveSim::publish() {
  std::uint16_t sw = statusword_bits(state_) | sw::kRemote;
  const bool powered = state_ == DriveState::kReadyToSwitchOn || state_ == DriveState::kSwitchedOn ||
                       state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive;
  if (powered) sw |= sw::kVoltageEnabled;
  if (std::abs(static_cast<double>(as_i32(od(obj::kTargetVelocity, 0))) - velocity_) < 1.0)
    sw |= sw::kTargetReached;
  if (heartbeat_losses_ > 0 && !consumer_last_) sw |= sw::kWarning;
  set_od(obj::kStatusword, 0, sw);
  set_od(obj::kVelocityActual, 0, from_i32(static_cast<std::int32_t>(std::lround(velocity_))));
  // Position wraps like a 32-bit encoder counter.
  set_od(obj::kPositionActual, 0,
         static_cast<std::uint32_t>(static_cast<std::int64_t>(std::llround(position_))));
}

Cia402SimThread::Cia402SimThread(std::vector<Cia402DriveSim*> sims, core::Duration period)
    : sims_(std::move(sims)) {
  thread_ = std::thread([this, period] {
    pthread_setname_np(pthread_self(), "fl-drivesim");
    MonotonicSystemClock clock;
    auto next = clock.now();
    while (!stop_.load()) {
      for (Cia402DriveSim* s : sims_) s->poll(clock.now());
      next += period;
      const auto now = clock.now();
      if (next < now) next = now;  // overrun: skip forward, never burst
      clock.sleep_until(next);
    }
  });
}

Cia402SimThread::~Cia402SimThread() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

}  // namespace followd::hal::sim
