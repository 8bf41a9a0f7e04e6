// SPDX-License-Identifier: Apache-2.0
#include "hal/linux/v4l2_device.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>

namespace followd::hal::v4l2 {

int SystemV4l2Device::open(const char* path, int flags) { return ::open(path, flags); }
int SystemV4l2Device::close(int fd) { return ::close(fd); }

int SystemV4l2Device::ioctl(int fd, unsigned long request, void* arg) {
  int rc = 0;
  do {
    rc = ::ioctl(fd, request, arg);
  } while (rc == -1 && errno == EINTR);
  return rc;
}

void* SystemV4l2Device::mmap(std::size_t length, int fd, off_t offset) {
  return ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset);
}

int SystemV4l2Device::munmap(void* addr, std::size_t length) { return ::munmap(addr, length); }
int SystemV4l2Device::poll(pollfd* fds, nfds_t count, int timeout_ms) {
  return ::poll(fds, count, timeout_ms);
}

}  // namespace followd::hal::v4l2
