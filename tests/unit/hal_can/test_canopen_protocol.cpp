// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include "hal/linux/canopen_protocol.hpp"

using namespace followd::hal;
using namespace followd::hal::canopen;

namespace {
can::Frame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  can::Frame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (auto b : bytes) f.data[i++] = b;
  return f;
}
}  // namespace

// CiA 402 table 31 patterns, with unrelated bits (voltage enabled 4, warning 7,
// remote 9, target reached 10) set to show they are ignored.
TEST(Statusword, every_state_is_decoded) {
  EXPECT_EQ(decode_statusword(0x0000), DriveState::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0250), DriveState::kSwitchOnDisabled);  // 0x40 | remote | voltage
  EXPECT_EQ(decode_statusword(0x0231), DriveState::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0233), DriveState::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x0637), DriveState::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x0217), DriveState::kQuickStopActive);  // bit 5 clear
  EXPECT_EQ(decode_statusword(0x021F), DriveState::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0208), DriveState::kFault);
  EXPECT_EQ(decode_statusword(0x0288), DriveState::kFault);  // warning bit does not matter
  // 0x01 without bit 5 (ready-to-switch-on bits but quick stop active) is undefined.
  EXPECT_EQ(decode_statusword(0x0001), DriveState::kUnknown);
}

TEST(Statusword, encoding_round_trips_for_every_state) {
  for (auto s : {DriveState::kNotReadyToSwitchOn, DriveState::kSwitchOnDisabled, DriveState::kReadyToSwitchOn,
                 DriveState::kSwitchedOn, DriveState::kOperationEnabled, DriveState::kQuickStopActive,
                 DriveState::kFaultReactionActive, DriveState::kFault}) {
    EXPECT_EQ(decode_statusword(statusword_bits(s)), s) << to_string(s);
  }
}

TEST(Sdo, expedited_upload_response_sizes_are_decoded) {
  // 0x4B = scs 2, n = 2 unused bytes, e, s: a 2-byte value 0x1234 of 0x6041:00.
  auto m = parse_sdo(frame(0x581, {0x4B, 0x41, 0x60, 0x00, 0x34, 0x12, 0xAA, 0xBB}), true);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::kUploadResponse);
  EXPECT_EQ(m->index, 0x6041);
  EXPECT_EQ(m->size, 2);
  EXPECT_EQ(m->value, 0x1234U);  // the unused bytes 0xAA 0xBB are not part of the value
  m = parse_sdo(frame(0x581, {0x4F, 0x61, 0x60, 0x00, 0x03, 0, 0, 0}), true);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->size, 1);
  EXPECT_EQ(m->value, 3U);
}

TEST(Sdo, abort_code_is_decoded_to_text) {
  // 0x80 = abort; code 0x06090030 little-endian in bytes 4-7.
  const auto m = parse_sdo(frame(0x582, {0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06}), true);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::kAbort);
  EXPECT_EQ(m->value, kSdoValueRange);
  EXPECT_EQ(sdo_abort_text(m->value), "invalid value for parameter (download only)");
  EXPECT_EQ(sdo_abort_text(kSdoNoObject), "object does not exist in the object dictionary");
  EXPECT_EQ(sdo_abort_text(0x12345678), "unknown abort code");
}

TEST(Sdo, download_request_round_trips) {
  const can::Frame f = make_sdo(5, {SdoKind::kDownloadRequest, 0x60FF, 0, 0xFFFFFC18, 4}, false);
  EXPECT_EQ(f.id, 0x605U);
  EXPECT_EQ(f.data[0], 0x23);  // ccs 1, n 0, e, s
  const auto m = parse_sdo(f, false);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->value, 0xFFFFFC18U);
  const can::Frame g = make_sdo(5, {SdoKind::kDownloadRequest, 0x6060, 0, 3, 1}, false);
  EXPECT_EQ(g.data[0], 0x2F);  // n = 3 unused bytes
}

TEST(Sdo, segmented_and_short_frames_are_rejected) {
  // 0x41: segmented upload response (e = 0) is not expedited: the client does not accept it.
  EXPECT_FALSE(parse_sdo(frame(0x581, {0x41, 0x00, 0x10, 0x00, 0x10, 0, 0, 0}), true));
  EXPECT_FALSE(parse_sdo(frame(0x581, {0x43, 0x00, 0x10, 0x00}), true));     // 4 bytes, not 8
  EXPECT_FALSE(parse_sdo(frame(0x501, {0x43, 0, 0, 0, 0, 0, 0, 0}), true));  // not an SDO COB-ID
}

TEST(Emcy, frame_is_parsed) {
  // 0x2310 over-current, error register 0x03 (generic + current), vendor bytes.
  const auto e = parse_emcy(frame(0x083, {0x10, 0x23, 0x03, 1, 2, 3, 4, 5}));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->node, 3);
  EXPECT_EQ(e->error_code, kEmcyOverCurrent);
  EXPECT_EQ(e->error_register, 0x03);
  EXPECT_EQ(e->vendor[4], 5);
  EXPECT_EQ(emcy_text(e->error_code), "current");
  EXPECT_EQ(emcy_text(kEmcyHeartbeat), "heartbeat (life guard) error");
  EXPECT_EQ(emcy_text(0xFF01), "device specific");
}

TEST(Emcy, wrong_length_or_sync_id_is_rejected) {
  EXPECT_FALSE(parse_emcy(frame(0x083, {0x10, 0x23, 0x03})));
  EXPECT_FALSE(parse_emcy(frame(0x080, {0, 0, 0, 0, 0, 0, 0, 0})));  // 0x080 is SYNC, node 0
}

TEST(Nmt, heartbeat_and_commands) {
  const auto hb = parse_heartbeat(make_heartbeat(7, NmtState::kOperational));
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->node, 7);
  EXPECT_EQ(hb->state, NmtState::kOperational);
  EXPECT_FALSE(parse_heartbeat(frame(0x707, {0x33})));  // not an NMT state
  const auto n = parse_nmt(make_nmt(NmtCommand::kResetNode, 0));
  ASSERT_TRUE(n);
  EXPECT_EQ(n->command, NmtCommand::kResetNode);
  EXPECT_FALSE(parse_nmt(frame(0x000, {0x55, 0x01})));
}
