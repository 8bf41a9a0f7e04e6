// SPDX-License-Identifier: Apache-2.0
#pragma once
// The kernel calls the V4L2 camera makes, behind one small interface so tests
// can replace the kernel with a fake that vanishes mid-stream or fails an
// ioctl with EIO / ENODEV. Every call has the syscall's contract: -1 (or
// MAP_FAILED) with errno set on failure.
#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace followd::hal::v4l2 {

class V4l2Device {
 public:
  virtual ~V4l2Device() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  /// Retries EINTR itself.
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(std::size_t length, int fd, off_t offset) = 0;  ///< PROT_READ|PROT_WRITE, MAP_SHARED
  virtual int munmap(void* addr, std::size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t count, int timeout_ms) = 0;
};

/// The real kernel.
class SystemV4l2Device final : public V4l2Device {
 public:
  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(std::size_t length, int fd, off_t offset) override;
  int munmap(void* addr, std::size_t length) override;
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override;
};

}  // namespace followd::hal::v4l2
