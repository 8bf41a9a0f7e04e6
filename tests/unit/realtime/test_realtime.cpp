// SPDX-License-Identifier: Apache-2.0
// daemon.require_realtime judges every real-time request in one place
// (app::RealtimeGrants), the CANopen master's bus thread fl-canopen included.
// The refusal is real: a forked child gives up the right to SCHED_FIFO
// (RLIMIT_RTPRIO = 0, and as root also its uid, which drops CAP_SYS_NICE).
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "app/realtime.hpp"
#include "hal/linux/canopen_drive.hpp"
#include "hal/sim/can_bus.hpp"

namespace followd::app {
namespace {

using std::chrono::milliseconds;

core::RtReport refused_fifo(const char* name) {
  core::RtReport r;
  r.policy_ok = false;
  r.summary = std::string(name) + ": unpinned, SCHED_FIFO 70 refused (Operation not permitted)";
  return r;
}

core::RtReport granted_fifo(const char* name) {
  core::RtReport r;
  r.summary = std::string(name) + ": unpinned, SCHED_FIFO 80";
  return r;
}

TEST(RealtimeGrants, a_refused_thread_stops_start_up_only_when_real_time_is_required) {
  RealtimeGrants g;
  g.add(granted_fifo("fl-servo"));
  g.add(refused_fifo("fl-canopen"));
  EXPECT_FALSE(g.may_start(/*require_realtime=*/true));
  EXPECT_TRUE(g.may_start(/*require_realtime=*/false));
  ASSERT_EQ(g.refused().size(), 1u);
  EXPECT_NE(g.refused()[0].find("fl-canopen"), std::string::npos);
}

TEST(RealtimeGrants, everything_granted_starts_even_when_required) {
  RealtimeGrants g;
  g.add(core::MemoryLockReport{true, "mlockall: memory locked"});
  g.add(granted_fifo("fl-servo"));
  g.add(core::RtReport{});  // a thread that asked for nothing (empty summary) is no refusal
  EXPECT_TRUE(g.may_start(true));
  EXPECT_TRUE(g.refused().empty());
}

TEST(RealtimeGrants, a_refused_memory_lock_counts_as_a_refusal) {
  RealtimeGrants g;
  g.add(core::MemoryLockReport{false, "mlockall refused (Cannot allocate memory)"});
  EXPECT_FALSE(g.may_start(true));
}

/// The master's bus thread as the daemon's drive starts it: configure() on
/// a bus with no drives (it gives up after the state-change time-out, the
/// thread is running by then). Returns the thread's reports.
std::vector<core::RtReport> start_master_bus_thread() {
  hal::sim::CanBus bus;
  auto end = bus.attach();
  hal::CanopenParams p;
  p.bus_thread_priority = 70;
  p.state_change_timeout_ms = 100;
  hal::canopen::CanopenDrive drive(*end, p);
  (void)drive.configure();  // kUnavailable: no boot-up from any drive
  for (int i = 0; i < 5000 && drive.thread_reports().empty(); ++i)
    std::this_thread::sleep_for(milliseconds(1));
  return drive.thread_reports();
}

TEST(RealtimeGrants, fl_canopen_refused_sched_fifo_stops_a_daemon_that_requires_real_time) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Exit code: bit set for each expectation that did not hold.
    const rlimit none{0, 0};
    if (setrlimit(RLIMIT_RTPRIO, &none) != 0) _exit(64);
    if (geteuid() == 0 && setuid(65534) != 0) _exit(65);  // root would keep CAP_SYS_NICE
    const std::vector<core::RtReport> reports = start_master_bus_thread();
    int bad = 0;
    if (reports.size() != 1) _exit(1);
    if (reports[0].ok()) bad |= 2;
    if (reports[0].summary.find("fl-canopen") == std::string::npos ||
        reports[0].summary.find("SCHED_FIFO 70 refused") == std::string::npos)
      bad |= 4;
    RealtimeGrants g;
    g.add(reports[0]);
    if (g.may_start(/*require_realtime=*/true)) bad |= 8;
    if (!g.may_start(/*require_realtime=*/false)) bad |= 16;
    _exit(bad);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "child died, status " << status;
  // 1: no report; 2: refusal not seen; 4: summary does not name it;
  // 8: require_realtime let it start; 16: without it the start was refused;
  // 64/65: the child could not give up its right to SCHED_FIFO.
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(RealtimeGrants, fl_canopen_granted_sched_fifo_lets_the_daemon_start) {
  if (geteuid() != 0) GTEST_SKIP() << "SCHED_FIFO needs root (CAP_SYS_NICE) here";
  const std::vector<core::RtReport> reports = start_master_bus_thread();
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_TRUE(reports[0].ok()) << reports[0].summary;
  RealtimeGrants g;
  g.add(reports[0]);
  EXPECT_TRUE(g.may_start(true));
}

}  // namespace
}  // namespace followd::app
