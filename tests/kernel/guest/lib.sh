# SPDX-License-Identifier: Apache-2.0
# Helpers sourced by the guest check scripts (bash, run as root inside qemu by
# run-in-qemu.sh; $KT_OUT is this run's output dir on the writable share).
set -u
kt_failures=0 kt_passes=0

# check "what" COMMAND... : runs COMMAND, records and prints PASS/FAIL.
check() {
  local what=$1; shift
  if "$@"; then echo "PASS: $what"; kt_passes=$((kt_passes + 1))
  else echo "FAIL: $what"; kt_failures=$((kt_failures + 1)); fi
}
fail() { echo "FAIL: $*"; kt_failures=$((kt_failures + 1)); }
pass() { echo "PASS: $*"; kt_passes=$((kt_passes + 1)); }

# finish: the script's verdict; no check at all is a failure, not a pass.
finish() {
  echo "SUMMARY: $kt_passes passed, $kt_failures failed"
  [[ $kt_passes -gt 0 && $kt_failures -eq 0 ]]
  exit $?
}

# vcan_up IFACE: creates a vcan interface. The module is NOT preloaded: it
# comes through the kernel's auto-loader, i.e. through guest-init's
# modprobe-host wrapper into the host's /lib/modules.
vcan_up() {
  ip link add dev "$1" type vcan && ip link set up "$1"
}

# candump_start IFACE FILE / candump_stop: records the bus in candump -L
# format ("(sec.usec) vcan0 123#DEADBEEF"). Started first, with a pause,
# so that the first frame is not sent before candump has bound its socket.
candump_start() {
  # Line-buffered, so a check can poll the file while the bus runs.
  stdbuf -oL candump -L "$1" >"$2" & kt_candump_pid=$!
  sleep 0.5
}
candump_stop() {
  sleep 0.2
  kill -INT "$kt_candump_pid" 2>/dev/null; wait "$kt_candump_pid" 2>/dev/null
  return 0
}

# vivid_load: loads vivid (it never auto-loads: no hardware) and prints the
# node of its first video capture device (no udev here, so no by-name links).
vivid_load() {
  modprobe vivid "$@" || return 1
  local n
  for n in /sys/class/video4linux/video*; do
    if grep -q 'vid-cap' "$n/name" 2>/dev/null; then echo "/dev/$(basename "$n")"; return 0; fi
  done
  return 1
}

# canopen_setting KEY [OPTS]: the effective [drive.canopen] value of KEY, from the
# daemon's own --print-config (so the checks follow the shipped defaults).
canopen_setting() {  # canopen_setting KEY [followd options...]
  local key=$1; shift
  "$KT_BIN/followd" "$@" --print-config | awk -v k="$key" '
    /^\[/ { in_sec = ($0 == "[drive.canopen]") }
    in_sec && $1 == k && $2 == "=" { v = $3; gsub(/"/, "", v); print v; exit }'
}

# wait_for SECONDS COMMAND...: polls COMMAND every 0.2 s; 1 on time-out.
wait_for() {
  local deadline=$(( $(date +%s) + $1 )); shift
  until "$@"; do
    [[ $(date +%s) -ge $deadline ]] && return 1
    sleep 0.2
  done
}

# The drive simulator runs under SCHED_FIFO (chrt -f 50 in the checks): real
# drives are hardware of their own that the master's CPU load cannot stall,
# but here they share the guest's one emulated CPU. At normal priority the
# simulator went silent for 600 ms in the middle of a bench run (measured on
# the bus: no TPDO, no heartbeat), and the master rightly faulted on stale
# feedback.
