#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# run-in-qemu.sh [options] SHARED_DIR GUEST_SCRIPT [ARGS...]
#
# Boots the host's Debian kernel under qemu (TCG, no KVM needed) with the host
# root read-only over virtio-9p and SHARED_DIR (the build dir) writable at the
# same path, runs `bash GUEST_SCRIPT ARGS...` in the guest as root, and exits
# with the guest script's verdict:
#   0   the guest script exited 0 AND the console shows GUEST-RC=0
#   1   anything else (guest failure, kernel panic, qemu error, time-out)
#   77  skipped: qemu cannot run here, or a --require'd binary is not built
# Options:
#   --name NAME        output dir SHARED_DIR/kernel/NAME (default: script name)
#   --timeout S        bound on the whole qemu run (default 180)
#   --require FILE     skip (77) when FILE is not an executable (its target
#                      has not landed yet); FOLLOWD_KERNEL_STRICT=1 fails instead
#   --need FILE        fail when FILE is not an executable (its target exists)
#   --require-sub BIN SUB   same, when BIN has no subcommand SUB yet
# Environment: FOLLOWD_QEMU_DEBUG=1 shows kernel messages (no `quiet`);
# FOLLOWD_QEMU_EXTRA="..." appends qemu options (used by the exit-status test).
set -uo pipefail
SKIP=77
name="" timeout_s=180 requires=() needs=() subs=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --name) name=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --require) requires+=("$2"); shift 2 ;;
    --need) needs+=("$2"); shift 2 ;;
    --require-sub) subs+=("$2|$3"); shift 3 ;;
    --) shift; break ;;
    -*) echo "run-in-qemu: unknown option $1" >&2; exit 1 ;;
    *) break ;;
  esac
done
[[ $# -ge 2 ]] || { echo "usage: run-in-qemu.sh [options] SHARED_DIR GUEST_SCRIPT [ARGS...]" >&2; exit 1; }
shared=$(cd "$1" && pwd) || { echo "run-in-qemu: no shared dir $1" >&2; exit 1; }
script=$(realpath "$2"); shift 2
name=${name:-$(basename "$script" .sh)}
here=$(cd "$(dirname "$0")" && pwd)

missing() {  # missing WHAT: skip, or fail under FOLLOWD_KERNEL_STRICT=1
  if [[ "${FOLLOWD_KERNEL_STRICT:-0}" == 1 ]]; then
    echo "run-in-qemu: FAIL: $1 (FOLLOWD_KERNEL_STRICT=1: every check must run)"; exit 1
  fi
  echo "run-in-qemu: SKIP: $1"; exit $SKIP
}
for f in "${needs[@]}"; do
  [[ -x "$f" ]] || { echo "run-in-qemu: FAIL: $name needs $f: its target exists but it is not built"; exit 1; }
done
for f in "${requires[@]}"; do
  [[ -x "$f" ]] || missing "$name needs $f, which is not built"
done
for s in "${subs[@]}"; do
  bin=${s%%|*} sub=${s#*|}
  [[ -x "$bin" ]] || missing "$name needs $bin, which is not built"
  # CLI11 prints the top-level help for an unknown word before --help, so
  # only a usage line naming the subcommand proves it exists.
  "$bin" "$sub" --help 2>&1 | grep -q "^Usage: .* $sub\b" || missing "$name needs \`$(basename "$bin") $sub\`, which this build does not have"
done

# Only "qemu cannot run at all" skips; everything after this is pass/fail.
qemu=$(command -v qemu-system-x86_64) || missing "qemu-system-x86_64 not installed (tools/install-deps.sh installs qemu-system-x86)"
kv=$(ls /lib/modules 2>/dev/null | sort -V | tail -1)
[[ -n "$kv" && -r /boot/vmlinuz-$kv ]] \
  || missing "no kernel image /boot/vmlinuz-${kv:-?} with /lib/modules (tools/install-deps.sh installs linux-image-amd64)"

# The kernel command line carries both paths; it cannot quote spaces safely.
out="$shared/kernel/$name"
for p in "$shared" "$script" "$out"; do
  [[ "$p" =~ ^[A-Za-z0-9_./+-]+$ ]] || { echo "run-in-qemu: FAIL: path '$p' has characters the kernel command line cannot carry"; exit 1; }
done
rm -rf "$out"; mkdir -p "$out"

t0=$(date +%s.%N)
"$here/make-initramfs.sh" "$kv" "$out/initramfs.cpio.gz" || { echo "run-in-qemu: FAIL: initramfs build"; exit 1; }

# The guest runs this (from the writable share): paths and arguments are
# quoted here, where bash can, instead of on the kernel command line.
{
  echo '#!/bin/bash'
  printf 'export KT_OUT=%q KT_SHARED=%q\n' "$out" "$shared"
  printf 'exec /bin/bash %q' "$script"; printf ' %q' "$@"; echo
} >"$out/guest-main.sh"
chmod 755 "$out/guest-main.sh"

quiet=quiet; [[ "${FOLLOWD_QEMU_DEBUG:-0}" == 1 ]] && quiet="loglevel=7"
cmd=(timeout -k 10 "$timeout_s" "$qemu" -machine q35 -accel tcg -cpu max -m 1024 -smp 1
     -nographic -no-reboot -nic none
     -kernel "/boot/vmlinuz-$kv" -initrd "$out/initramfs.cpio.gz"
     -append "console=ttyS0 $quiet panic=-1 hostdir=$shared guestcmd=$out/guest-main.sh"
     -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap
     -virtfs "local,path=$shared,mount_tag=work,security_model=none"
     -device isa-debug-exit,iobase=0xf4,iosize=0x04)
# shellcheck disable=SC2206
[[ -n "${FOLLOWD_QEMU_EXTRA:-}" ]] && cmd+=(${FOLLOWD_QEMU_EXTRA})
echo "run-in-qemu: $name: kernel $kv, timeout ${timeout_s}s"
echo "run-in-qemu: ${cmd[*]}"
# The serial console without SeaBIOS's escape sequences and \r line ends.
clean_console() { sed -u -e 's/\r//g' -e 's/\x1b\[[0-9;?]*[A-Za-z]//g' -e 's/\x1b[c=>]//g'; }
"${cmd[@]}" </dev/null 2>&1 | tee "$out/console.raw" | clean_console | sed -u 's/^/guest| /'
q=${PIPESTATUS[0]}
t1=$(date +%s.%N)
clean_console <"$out/console.raw" >"$out/console.log"
wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.1f", b-a}')

# qemu's exit status q: isa-debug-exit gives (byte<<1)|1 and the guest wrote
# rc+1, so an odd q >= 3 is the guest's rc; 0 is a panic / plain power-off
# (with panic=-1 -no-reboot), 1 is qemu's own error, 124 the time-out.
case $q in
  0)   verdict="guest never reported (kernel panic, /init died or plain power-off)" ;;
  1)   verdict="qemu failed (bad option, missing file, ...)" ;;
  124) verdict="timed out after ${timeout_s}s" ;;
  137) verdict="qemu killed (did not stop on SIGTERM after the time-out)" ;;
  *) if (( q >= 3 && q % 2 == 1 )); then
       rc=$(( (q >> 1) - 1 ))
       verdict="guest script exited $rc"
     else verdict="unexpected qemu exit status $q"; fi ;;
esac
echo "run-in-qemu: $name: qemu exit status $q: $verdict; wall time ${wall}s"
if [[ $q -eq 3 ]] && grep -qx 'GUEST-RC=0' "$out/console.log"; then
  echo "run-in-qemu: PASS: $name"; exit 0
fi
[[ $q -eq 3 ]] && echo "run-in-qemu: exit status says 0 but the console has no GUEST-RC=0 line"
echo "run-in-qemu: FAIL: $name ($verdict); console: $out/console.log"
exit 1
