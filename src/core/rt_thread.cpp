// SPDX-License-Identifier: Apache-2.0
#include "core/rt_thread.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace followd::core {
namespace {

std::string errno_text(int err) { return std::string(std::strerror(err)); }

}  // namespace

RtReport apply_to_current_thread(const ThreadSpec& spec) {
  RtReport r;
  std::string& s = r.summary;
  s = spec.name + ":";
  // The kernel truncates nothing for us: names over 15 chars are refused.
  if (const int err = pthread_setname_np(pthread_self(), spec.name.substr(0, 15).c_str()); err != 0) {
    r.name_ok = false;
    s += " name refused (" + errno_text(err) + ")";
  }
  if (spec.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(spec.cpu), &set);
    if (const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set); err != 0) {
      r.affinity_ok = false;
      s += " cpu " + std::to_string(spec.cpu) + " refused (" + errno_text(err) + ")";
    } else {
      s += " pinned to cpu " + std::to_string(spec.cpu);
    }
  } else {
    s += " unpinned";
  }
  if (spec.policy == SchedPolicy::kFifo) {
    sched_param param{};
    param.sched_priority = spec.priority;
    if (const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); err != 0) {
      r.policy_ok = false;
      s += ", SCHED_FIFO " + std::to_string(spec.priority) + " refused (" + errno_text(err) + ")";
    } else {
      s += ", SCHED_FIFO " + std::to_string(spec.priority);
    }
  } else {
    s += ", SCHED_OTHER";
  }
  return r;
}

MemoryLockReport lock_all_memory() {
  MemoryLockReport r;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.ok = true;
    r.summary = "mlockall: memory locked";
  } else {
    r.summary = "mlockall refused (" + errno_text(errno) + ")";
  }
  return r;
}

}  // namespace followd::core
