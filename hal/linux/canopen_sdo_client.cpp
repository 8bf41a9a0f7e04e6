// SPDX-License-Identifier: Apache-2.0
#include "hal/linux/canopen_sdo_client.hpp"

#include <cstdio>

namespace followd::hal::canopen {

namespace {
std::string describe(std::uint8_t node, const SdoMessage& m, const char* what) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "node %u 0x%04X:%02X %s: ", unsigned{node}, unsigned{m.index},
                unsigned{m.subindex}, what);
  return buf;
}
}  // namespace

Status SdoClient::upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t& value) {
  SdoMessage reply;
  const Status s = transfer(node, {SdoKind::kUploadRequest, index, sub, 0, 0}, reply);
  if (s == Status::kOk) value = reply.value;
  return s;
}

Status SdoClient::download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                           std::uint8_t size) {
  if (size != 1 && size != 2 && size != 4) return Status::kInvalid;
  SdoMessage reply;
  return transfer(node, {SdoKind::kDownloadRequest, index, sub, value, size}, reply);
}

Status SdoClient::transfer(std::uint8_t node, const SdoMessage& request, SdoMessage& reply) {
  const std::lock_guard call(call_mutex_);
  const char* what = request.kind == SdoKind::kUploadRequest ? "upload" : "download";
  {
    const std::lock_guard lock(mutex_);
    awaited_node_ = node;
    reply_.reset();
    last_abort_ = 0;
  }
  auto fail = [&](Status s, std::string text) {
    const std::lock_guard lock(mutex_);
    awaited_node_ = 0;
    last_error_ = describe(node, request, what) + text;
    return s;
  };
  if (bus_.send(make_sdo(node, request, false)) != Status::kOk) return fail(Status::kBusError, "send failed");

  std::unique_lock lock(mutex_);
  const bool answered = cv_.wait_for(lock, timeout_, [&] { return reply_.has_value(); });
  awaited_node_ = 0;
  if (!answered) {
    lock.unlock();
    // Tell the server we gave up, so a late reply is not taken for the next request.
    (void)bus_.send(
        make_sdo(node, {SdoKind::kAbort, request.index, request.subindex, kSdoTimeout, 4}, false));
    return fail(Status::kTimeout, "no answer (SDO time-out)");
  }
  reply = *reply_;
  lock.unlock();
  if (reply.kind == SdoKind::kAbort) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "SDO abort 0x%08X (%s)", reply.value,
                  std::string(sdo_abort_text(reply.value)).c_str());
    {
      const std::lock_guard l(mutex_);
      last_abort_ = reply.value;
    }
    return fail(Status::kDeviceFault, buf);
  }
  const SdoKind expected =
      request.kind == SdoKind::kUploadRequest ? SdoKind::kUploadResponse : SdoKind::kDownloadResponse;
  if (reply.kind != expected || reply.index != request.index || reply.subindex != request.subindex)
    return fail(Status::kInvalid, "reply does not match the request");
  return Status::kOk;
}

bool SdoClient::on_frame(const can::Frame& f) {
  const std::uint8_t node = node_of(f.id, kSdoTxBase);
  if (node == 0) return false;
  const auto m = parse_sdo(f, true);
  const std::lock_guard lock(mutex_);
  if (node != awaited_node_ || !m || reply_) return false;
  reply_ = *m;
  cv_.notify_one();
  return true;
}

std::string SdoClient::last_error() const {
  const std::lock_guard lock(mutex_);
  return last_error_;
}

std::uint32_t SdoClient::last_abort_code() const {
  const std::lock_guard lock(mutex_);
  return last_abort_;
}

}  // namespace followd::hal::canopen
