// SPDX-License-Identifier: Apache-2.0
#include "hal/linux/canopen_protocol.hpp"

namespace followd::hal::canopen {

std::uint32_t get_le(const std::uint8_t* p, std::size_t bytes) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < bytes && i < 4; ++i) v |= std::uint32_t{p[i]} << (8 * i);
  return v;
}

void put_le(std::uint8_t* p, std::size_t bytes, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < bytes && i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

namespace {
bool is_plain(const can::Frame& f) noexcept { return !f.error && !f.rtr && !f.extended; }
}  // namespace

// --- NMT ------------------------------------------------------------------------
can::Frame make_nmt(NmtCommand cmd, std::uint8_t node) {
  can::Frame f;
  f.id = kNmtCobId;
  f.len = 2;
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node;
  return f;
}

std::optional<NmtRequest> parse_nmt(const can::Frame& f) {
  if (!is_plain(f) || f.id != kNmtCobId || f.len != 2 || f.data[1] > 127) return std::nullopt;
  switch (f.data[0]) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82:
      return NmtRequest{static_cast<NmtCommand>(f.data[0]), f.data[1]};
    default:
      return std::nullopt;
  }
}

can::Frame make_heartbeat(std::uint8_t node, NmtState state) {
  can::Frame f;
  f.id = kHeartbeatBase + node;
  f.len = 1;
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

std::optional<Heartbeat> parse_heartbeat(const can::Frame& f) {
  const std::uint8_t node = node_of(f.id, kHeartbeatBase);
  if (!is_plain(f) || node == 0 || f.len != 1) return std::nullopt;
  switch (f.data[0] & 0x7F) {  // bit 7 is the node-guarding toggle bit
    case 0x00:
    case 0x04:
    case 0x05:
    case 0x7F:
      return Heartbeat{node, static_cast<NmtState>(f.data[0] & 0x7F)};
    default:
      return std::nullopt;
  }
}

std::string_view to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
  }
  return "?";
}

// --- SDO ---------------------------------------------------------------------------
// Command byte (CiA 301 7.2.4.3): bits 7-5 the command specifier, for
// expedited transfers bit 1 (e) set, bit 0 (s) "size indicated" and bits 3-2
// the number of unused bytes n = 4 - size.
namespace {
constexpr std::uint8_t kCcsDownload = 1, kCcsUpload = 2, kCsAbort = 4, kScsDownload = 3, kScsUpload = 2;
constexpr std::uint8_t expedited_byte(std::uint8_t cs, std::uint8_t size) {
  if (size == 0) return static_cast<std::uint8_t>((cs << 5) | 0x02);
  return static_cast<std::uint8_t>((cs << 5) | ((4 - size) << 2) | 0x03);
}
}  // namespace

can::Frame make_sdo(std::uint8_t node, const SdoMessage& m, bool from_server) {
  can::Frame f;
  f.len = 8;
  const bool server_frame = m.kind == SdoKind::kUploadResponse || m.kind == SdoKind::kDownloadResponse ||
                            (m.kind == SdoKind::kAbort && from_server);
  f.id = (server_frame ? kSdoTxBase : kSdoRxBase) + node;
  const std::uint8_t size = m.size > 4 ? 4 : m.size;
  std::uint32_t payload = m.value;
  switch (m.kind) {
    case SdoKind::kUploadRequest:
      f.data[0] = kCcsUpload << 5;
      payload = 0;
      break;
    case SdoKind::kUploadResponse:
      f.data[0] = expedited_byte(kScsUpload, size);
      break;
    case SdoKind::kDownloadRequest:
      f.data[0] = expedited_byte(kCcsDownload, size);
      break;
    case SdoKind::kDownloadResponse:
      f.data[0] = kScsDownload << 5;
      payload = 0;
      break;
    case SdoKind::kAbort:
      f.data[0] = kCsAbort << 5;
      break;
  }
  put_le(&f.data[1], 2, m.index);
  f.data[3] = m.subindex;
  if (size != 0 && m.kind != SdoKind::kAbort) payload &= size == 4 ? 0xFFFFFFFFU : ((1U << (8 * size)) - 1);
  put_le(&f.data[4], 4, payload);
  return f;
}

std::optional<SdoMessage> parse_sdo(const can::Frame& f, bool from_server) {
  const std::uint32_t base = from_server ? kSdoTxBase : kSdoRxBase;
  if (!is_plain(f) || node_of(f.id, base) == 0 || f.len != 8) return std::nullopt;
  SdoMessage m;
  m.index = static_cast<std::uint16_t>(get_le(&f.data[1], 2));
  m.subindex = f.data[3];
  const std::uint8_t b0 = f.data[0];
  const std::uint8_t cs = b0 >> 5;
  const bool expedited = (b0 & 0x02) != 0;
  const bool sized = (b0 & 0x01) != 0;
  const auto n = static_cast<std::uint8_t>((b0 >> 2) & 0x03);
  if (cs == kCsAbort) {
    m.kind = SdoKind::kAbort;
    m.value = get_le(&f.data[4], 4);
    return m;
  }
  if (from_server) {
    if (cs == kScsDownload && (b0 & 0x1F) == 0) {
      m.kind = SdoKind::kDownloadResponse;
      return m;
    }
    if (cs != kScsUpload || !expedited || (b0 & 0x10) != 0) return std::nullopt;
    m.kind = SdoKind::kUploadResponse;
  } else {
    if (cs == kCcsUpload && (b0 & 0x1F) == 0) {
      m.kind = SdoKind::kUploadRequest;
      return m;
    }
    if (cs != kCcsDownload || !expedited || (b0 & 0x10) != 0) return std::nullopt;
    m.kind = SdoKind::kDownloadRequest;
  }
  if (!sized && n != 0) return std::nullopt;  // n is only meaningful with s = 1
  m.size = sized ? static_cast<std::uint8_t>(4 - n) : 0;
  m.value = get_le(&f.data[4], sized ? m.size : 4);
  return m;
}

std::string_view sdo_abort_text(std::uint32_t code) noexcept {
  switch (code) {
    case kSdoToggleBit:
      return "toggle bit not alternated";
    case kSdoTimeout:
      return "SDO protocol timed out";
    case kSdoCommandInvalid:
      return "client/server command specifier not valid or unknown";
    case 0x05040005:
      return "out of memory";
    case kSdoUnsupportedAccess:
      return "unsupported access to an object";
    case kSdoWriteOnly:
      return "attempt to read a write only object";
    case kSdoReadOnly:
      return "attempt to write a read only object";
    case kSdoNoObject:
      return "object does not exist in the object dictionary";
    case kSdoNotMappable:
      return "object cannot be mapped to the PDO";
    case kSdoPdoTooLong:
      return "number and length of objects to be mapped would exceed PDO length";
    case 0x06040043:
      return "general parameter incompatibility";
    case 0x06040047:
      return "general internal incompatibility in the device";
    case kSdoHardwareError:
      return "access failed due to a hardware error";
    case kSdoLengthMismatch:
      return "data type does not match, length of service parameter does not match";
    case 0x06070012:
      return "data type does not match, length of service parameter too high";
    case 0x06070013:
      return "data type does not match, length of service parameter too low";
    case kSdoNoSubindex:
      return "sub-index does not exist";
    case kSdoValueRange:
      return "invalid value for parameter (download only)";
    case 0x06090031:
      return "value of parameter written too high";
    case 0x06090032:
      return "value of parameter written too low";
    case kSdoGeneralError:
      return "general error";
    case kSdoCannotTransfer:
      return "data cannot be transferred or stored to the application";
    case 0x08000021:
      return "data cannot be transferred because of local control";
    case kSdoDeviceState:
      return "data cannot be transferred because of the present device state";
    case 0x08000023:
      return "object dictionary dynamic generation fails or no object dictionary";
    default:
      return "unknown abort code";
  }
}

// --- EMCY ----------------------------------------------------------------------------
can::Frame make_emcy(const Emergency& e) {
  can::Frame f;
  f.id = kEmcyBase + e.node;
  f.len = 8;
  put_le(&f.data[0], 2, e.error_code);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < 5; ++i) f.data[3 + i] = e.vendor[i];
  return f;
}

std::optional<Emergency> parse_emcy(const can::Frame& f) {
  const std::uint8_t node = node_of(f.id, kEmcyBase);
  if (!is_plain(f) || node == 0 || f.len != 8) return std::nullopt;
  Emergency e;
  e.node = node;
  e.error_code = static_cast<std::uint16_t>(get_le(&f.data[0], 2));
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < 5; ++i) e.vendor[i] = f.data[3 + i];
  return e;
}

std::string_view emcy_text(std::uint16_t code) noexcept {
  if (code == kEmcyNoError) return "error reset or no error";
  if (code == kEmcyHeartbeat) return "heartbeat (life guard) error";
  if ((code & 0xFF00) == 0xFF00) return "device specific";
  switch (code >> 12) {
    case 0x1:
      return "generic error";
    case 0x2:
      return "current";
    case 0x3:
      return "voltage";
    case 0x4:
      return "temperature";
    case 0x5:
      return "device hardware";
    case 0x6:
      return "device software";
    case 0x7:
      return "additional modules";
    case 0x8:
      return "monitoring (communication, control)";
    case 0x9:
      return "external error";
    case 0xF:
      return "additional functions";
    default:
      return "unknown error class";
  }
}

// --- CiA 402 state machine ------------------------------------------------------------
// Statusword patterns (CiA 402 table 31): mask 0x4F for the states whose
// quick-stop bit (5) is "don't care", 0x6F for the others.
DriveState decode_statusword(std::uint16_t s) noexcept {
  switch (s & 0x4F) {
    case 0x00:
      return DriveState::kNotReadyToSwitchOn;
    case 0x40:
      return DriveState::kSwitchOnDisabled;
    case 0x0F:
      return DriveState::kFaultReactionActive;
    case 0x08:
      return DriveState::kFault;
    default:
      break;
  }
  switch (s & 0x6F) {
    case 0x21:
      return DriveState::kReadyToSwitchOn;
    case 0x23:
      return DriveState::kSwitchedOn;
    case 0x27:
      return DriveState::kOperationEnabled;
    case 0x07:
      return DriveState::kQuickStopActive;
    default:
      return DriveState::kUnknown;
  }
}

std::uint16_t statusword_bits(DriveState s) noexcept {
  switch (s) {
    case DriveState::kNotReadyToSwitchOn:
      return 0x00;
    case DriveState::kSwitchOnDisabled:
      return 0x40;
    case DriveState::kReadyToSwitchOn:
      return 0x21;
    case DriveState::kSwitchedOn:
      return 0x23;
    case DriveState::kOperationEnabled:
      return 0x27;
    case DriveState::kQuickStopActive:
      return 0x07;
    case DriveState::kFaultReactionActive:
      return 0x0F;
    case DriveState::kFault:
      return 0x08;
    case DriveState::kUnknown:
      return 0x4F;
  }
  return 0x4F;
}

std::string_view to_string(DriveState s) noexcept {
  switch (s) {
    case DriveState::kNotReadyToSwitchOn:
      return "not ready to switch on";
    case DriveState::kSwitchOnDisabled:
      return "switch on disabled";
    case DriveState::kReadyToSwitchOn:
      return "ready to switch on";
    case DriveState::kSwitchedOn:
      return "switched on";
    case DriveState::kOperationEnabled:
      return "operation enabled";
    case DriveState::kQuickStopActive:
      return "quick stop active";
    case DriveState::kFaultReactionActive:
      return "fault reaction active";
    case DriveState::kFault:
      return "fault";
    case DriveState::kUnknown:
      return "unknown";
  }
  return "?";
}

}  // namespace followd::hal::canopen
