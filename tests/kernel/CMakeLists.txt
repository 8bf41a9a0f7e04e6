# SPDX-License-Identifier: Apache-2.0
# Real-kernel tests: each boots Debian's kernel under qemu (TCG, no KVM) with
# the host root read-only and this build dir writable, and runs one guest
# script against vcan / vivid (see run-in-qemu.sh). They skip (77) only when
# qemu cannot run at all, or when a project binary a check drives has not
# landed yet; FOLLOWD_KERNEL_STRICT=1 turns the latter into a failure.
set(kt ${CMAKE_CURRENT_SOURCE_DIR})
set(run ${kt}/run-in-qemu.sh)
set(bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})

# followd_kernel_test(NAME COMMAND...): one qemu-booting ctest. One guest at a
# time (RESOURCE_LOCK): qemu TCG is CPU-bound and the machine has 2 cores.
function(followd_kernel_test name)
  add_test(NAME kernel_${name} COMMAND ${ARGN})
  set_tests_properties(kernel_${name} PROPERTIES LABELS kernel TIMEOUT 600
                       SKIP_RETURN_CODE 77 RESOURCE_LOCK qemu)
endfunction()

# kernel_needs(VAR BINARY...): run-in-qemu.sh options for project binaries.
# A binary whose target is in this tree must be built (--need: failure when
# missing); one whose target has not landed yet skips the check (--require).
function(kernel_needs var)
  set(args)
  foreach(b ${ARGN})
    if(TARGET ${b})
      list(APPEND args --need $<TARGET_FILE:${b}>)
    else()
      list(APPEND args --require ${bin}/${b})
    endif()
  endforeach()
  set(${var} ${args} PARENT_SCOPE)
endfunction()

# The harness: its exit-status mapping, and the trace checker (no qemu).
followd_kernel_test(exit_status ${kt}/check-exit-status.sh ${CMAKE_BINARY_DIR})
add_test(NAME kernel_canlog_selftest COMMAND python3 ${kt}/check-canlog.py)
set_tests_properties(kernel_canlog_selftest PROPERTIES LABELS kernel TIMEOUT 60)

# Distribution tools only: boot, modules, vcan, vivid.
followd_kernel_test(smoke ${run} --name smoke ${CMAKE_BINARY_DIR} ${kt}/guest/smoke.sh)

# The project's binaries on the real kernel.
kernel_needs(can_needs followd followd-drive-sim)
followd_kernel_test(can_bench ${run} --name can_bench --timeout 420 ${can_needs}
                    --require-sub ${bin}/followd bench
                    ${CMAKE_BINARY_DIR} ${kt}/guest/can_bench.sh ${bin})

kernel_needs(daemon_needs followd followd-drive-sim)
followd_kernel_test(daemon ${run} --name daemon --timeout 420 ${daemon_needs}
                    --require-sub ${bin}/followd run
                    ${CMAKE_BINARY_DIR} ${kt}/guest/daemon.sh ${bin})

kernel_needs(v4l2_needs followd-v4l2-probe)
followd_kernel_test(v4l2_probe ${run} --name v4l2_probe --timeout 400 ${v4l2_needs}
                    ${CMAKE_BINARY_DIR} ${kt}/guest/v4l2_probe.sh ${bin})
