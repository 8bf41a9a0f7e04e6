#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# check-exit-status.sh SHARED_DIR: the harness's own pitfalls. A failing guest
# script, a kernel panic (qemu exits 0), a qemu error (qemu exits 1, the same
# code isa-debug-exit gives for a written 0) and a hung guest must each make
# run-in-qemu.sh exit 1 with the matching diagnosis, never 0.
set -u
shared=$1
here=$(cd "$(dirname "$0")" && pwd)
run=$here/run-in-qemu.sh
fail=0
expect_failure() {  # name, text the verdict must contain, run-in-qemu args...
  local name=$1 text=$2; shift 2
  local out rc
  out=$("$run" --name "selftest-$name" "$@" 2>&1); rc=$?
  printf '%s\n' "$out" | sed "s/^/  [$name] /"
  if [[ $rc -eq 77 ]]; then echo "SKIP: qemu cannot run here"; exit 77; fi
  if [[ $rc -ne 1 ]]; then echo "FAIL: $name: run-in-qemu exited $rc, want 1"; fail=1
  elif ! grep -qF -- "$text" <<<"$out"; then echo "FAIL: $name: verdict lacks '$text'"; fail=1
  else echo "PASS: $name reads as failure ($text)"; fi
}
expect_failure exit-7 "guest script exited 7" "$shared" "$here/guest/selftest/exit-7.sh"
expect_failure panic "guest never reported (kernel panic" "$shared" "$here/guest/selftest/panic.sh"
FOLLOWD_QEMU_EXTRA="-device no-such-device" \
  expect_failure qemu-error "qemu failed" "$shared" "$here/guest/selftest/exit-7.sh"
# Boot takes about 5 s here; 20 s cannot be reached by a guest that sleeps 1 h.
expect_failure hang "timed out after 20s" --timeout 20 "$shared" "$here/guest/selftest/hang.sh"
exit $fail
