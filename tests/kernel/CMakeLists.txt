# SPDX-License-Identifier: Apache-2.0
# Real-kernel tests: each boots Debian's kernel under qemu (TCG, no KVM) with
# the host root read-only and this build dir writable, and runs one guest
# script against vcan / vivid (see run-in-qemu.sh). They skip (77) only when
# qemu cannot run at all, or when the project binary a check needs is not
# built yet; FOLLOWD_KERNEL_STRICT=1 turns the latter into a failure.
set(kt ${CMAKE_CURRENT_SOURCE_DIR})
set(run ${kt}/run-in-qemu.sh)

# followd_kernel_test(NAME COMMAND...): one qemu-booting ctest. One guest at a
# time (RESOURCE_LOCK): qemu TCG is CPU-bound and the machine has 2 cores.
function(followd_kernel_test name)
  add_test(NAME kernel_${name} COMMAND ${ARGN})
  set_tests_properties(kernel_${name} PROPERTIES LABELS kernel TIMEOUT 400
                       SKIP_RETURN_CODE 77 RESOURCE_LOCK qemu)
endfunction()

followd_kernel_test(exit_status ${kt}/check-exit-status.sh ${CMAKE_BINARY_DIR})
followd_kernel_test(smoke ${run} --name smoke ${CMAKE_BINARY_DIR} ${kt}/guest/smoke.sh)
