// SPDX-License-Identifier: Apache-2.0
#pragma once
// The CANopen subset followd speaks (CiA 301 NMT, expedited SDO, PDO,
// heartbeat, EMCY; CiA 402 controlword/statusword), as pure encode/decode
// functions shared by the master (canopen_drive) and the drive simulator
// (hal/sim/cia402_drive_sim). Decoders check every length and field and
// return nullopt for anything malformed: a bad frame is ignored, never acted on.
#include <cstdint>
#include <optional>
#include <string_view>

#include "hal/linux/can_transport.hpp"

namespace followd::hal::canopen {

// --- COB-IDs (CiA 301 predefined connection set) ---------------------------
inline constexpr std::uint32_t kNmtCobId = 0x000;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kSdoTxBase = 0x580;  ///< server -> client
inline constexpr std::uint32_t kSdoRxBase = 0x600;  ///< client -> server
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

/// The node id of a predefined-set COB-ID `id` with function base `base`, or 0.
[[nodiscard]] constexpr std::uint8_t node_of(std::uint32_t id, std::uint32_t base) noexcept {
  return (id > base && id <= base + 127) ? static_cast<std::uint8_t>(id - base) : 0;
}

// --- NMT --------------------------------------------------------------------
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};
/// NMT state as sent in heartbeats.
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};
[[nodiscard]] can::Frame make_nmt(NmtCommand cmd, std::uint8_t node /*0 = all*/);
struct NmtRequest {
  NmtCommand command;
  std::uint8_t node;  ///< 0 = all nodes
};
[[nodiscard]] std::optional<NmtRequest> parse_nmt(const can::Frame& f);

[[nodiscard]] can::Frame make_heartbeat(std::uint8_t node, NmtState state);
struct Heartbeat {
  std::uint8_t node;
  NmtState state;
};
[[nodiscard]] std::optional<Heartbeat> parse_heartbeat(const can::Frame& f);
[[nodiscard]] std::string_view to_string(NmtState s) noexcept;

// --- Expedited SDO ------------------------------------------------------------
enum class SdoKind : std::uint8_t {
  kUploadRequest,     ///< client asks to read
  kUploadResponse,    ///< server answers with data
  kDownloadRequest,   ///< client writes data
  kDownloadResponse,  ///< server confirms a write
  kAbort,             ///< either side aborts; `value` holds the abort code
};
struct SdoMessage {
  SdoKind kind = SdoKind::kUploadRequest;
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t value = 0;  ///< data (little-endian on the wire) or abort code
  std::uint8_t size = 0;    ///< data bytes 1..4; 0 = size not indicated
};
/// Builds the 8-byte SDO frame for `node` (request -> 0x600+node, response
/// and server abort -> 0x580+node; `from_server` chooses for kAbort).
[[nodiscard]] can::Frame make_sdo(std::uint8_t node, const SdoMessage& m, bool from_server);
/// Decodes an expedited SDO frame. Segmented/block transfers are nullopt for
/// the client; the server answers them with abort kSdoCommandInvalid.
[[nodiscard]] std::optional<SdoMessage> parse_sdo(const can::Frame& f, bool from_server);

// Abort codes (CiA 301 table 22) that followd produces or explains.
inline constexpr std::uint32_t kSdoToggleBit = 0x05030000;
inline constexpr std::uint32_t kSdoTimeout = 0x05040000;
inline constexpr std::uint32_t kSdoCommandInvalid = 0x05040001;
inline constexpr std::uint32_t kSdoUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kSdoWriteOnly = 0x06010001;
inline constexpr std::uint32_t kSdoReadOnly = 0x06010002;
inline constexpr std::uint32_t kSdoNoObject = 0x06020000;
inline constexpr std::uint32_t kSdoNotMappable = 0x06040041;
inline constexpr std::uint32_t kSdoPdoTooLong = 0x06040042;
inline constexpr std::uint32_t kSdoHardwareError = 0x06060000;
inline constexpr std::uint32_t kSdoLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kSdoNoSubindex = 0x06090011;
inline constexpr std::uint32_t kSdoValueRange = 0x06090030;
inline constexpr std::uint32_t kSdoGeneralError = 0x08000000;
inline constexpr std::uint32_t kSdoCannotTransfer = 0x08000020;
inline constexpr std::uint32_t kSdoDeviceState = 0x08000022;
/// Text of a CiA 301 abort code ("unknown abort code" for others).
[[nodiscard]] std::string_view sdo_abort_text(std::uint32_t code) noexcept;

// --- EMCY -------------------------------------------------------------------
struct Emergency {
  std::uint8_t node = 0;
  std::uint16_t error_code = 0;     ///< 0x0000 = error reset / no error
  std::uint8_t error_register = 0;  ///< object 0x1001
  std::uint8_t vendor[5]{};
};
[[nodiscard]] can::Frame make_emcy(const Emergency& e);
[[nodiscard]] std::optional<Emergency> parse_emcy(const can::Frame& f);
/// The CiA 301/402 class of an EMCY error code ("current", "voltage", ...).
[[nodiscard]] std::string_view emcy_text(std::uint16_t error_code) noexcept;
inline constexpr std::uint16_t kEmcyNoError = 0x0000;
inline constexpr std::uint16_t kEmcyOverCurrent = 0x2310;
inline constexpr std::uint16_t kEmcyHeartbeat = 0x8130;  ///< life guard / heartbeat error

// --- CiA 402 ------------------------------------------------------------------
namespace obj {
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016;
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;
inline constexpr std::uint16_t kRpdo1Comm = 0x1400;
inline constexpr std::uint16_t kRpdo1Map = 0x1600;
inline constexpr std::uint16_t kTpdo1Comm = 0x1800;
inline constexpr std::uint16_t kTpdo2Comm = 0x1801;
inline constexpr std::uint16_t kTpdo1Map = 0x1A00;
inline constexpr std::uint16_t kTpdo2Map = 0x1A01;
inline constexpr std::uint16_t kAbortConnectionOption = 0x6007;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kProfileAcceleration = 0x6083;
inline constexpr std::uint16_t kProfileDeceleration = 0x6084;
inline constexpr std::uint16_t kQuickStopDeceleration = 0x6085;
inline constexpr std::uint16_t kTargetVelocity = 0x60FF;
}  // namespace obj

inline constexpr std::int8_t kProfileVelocityMode = 3;
inline constexpr std::uint16_t kDeviceProfile402 = 402;        ///< low word of 0x1000
inline constexpr std::uint32_t kPdoCobIdInvalid = 0x80000000;  ///< bit 31 of 0x14xx/0x18xx:1

/// A PDO mapping entry (0x16xx / 0x1Axx sub 1..8): index, subindex, bit length.
[[nodiscard]] constexpr std::uint32_t pdo_map_entry(std::uint16_t index, std::uint8_t sub,
                                                    std::uint8_t bits) noexcept {
  return (std::uint32_t{index} << 16) | (std::uint32_t{sub} << 8) | bits;
}

namespace cw {  // controlword commands (CiA 402 table 30)
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kFaultReset = 0x0080;  ///< acts on the rising edge of bit 7
inline constexpr std::uint16_t kHalt = 0x0100;
}  // namespace cw

/// The CiA 402 power state machine states (statusword bits 0-3, 5, 6).
enum class DriveState : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  ///< a bit pattern the standard does not define
};
[[nodiscard]] DriveState decode_statusword(std::uint16_t statusword) noexcept;
/// The statusword bits 0-3, 5, 6 of `s` (what a drive reports in that state).
[[nodiscard]] std::uint16_t statusword_bits(DriveState s) noexcept;
[[nodiscard]] std::string_view to_string(DriveState s) noexcept;
namespace sw {
inline constexpr std::uint16_t kVoltageEnabled = 1U << 4;
inline constexpr std::uint16_t kWarning = 1U << 7;
inline constexpr std::uint16_t kRemote = 1U << 9;
inline constexpr std::uint16_t kTargetReached = 1U << 10;
}  // namespace sw

// Little-endian helpers for PDO and SDO payloads.
[[nodiscard]] std::uint32_t get_le(const std::uint8_t* p, std::size_t bytes) noexcept;
void put_le(std::uint8_t* p, std::size_t bytes, std::uint32_t v) noexcept;

}  // namespace followd::hal::canopen
