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
# format ("(sec.usec) vcan0 123#DEADBEEF"). Both wait on conditions, not
# fixed pauses (under load a fixed 0.5 s was not always enough): start
# returns once the kernel lists candump's receiver on IFACE, so the first
# frame cannot go out before candump has bound its socket; stop sends a
# sentinel frame (29-bit id, which no CANopen node here uses) and waits
# until candump has written it, so every frame before it is in the file,
# then removes the sentinel from the recording.
kt_sentinel=1FFFFFFF
candump_start() {
  local before; before=$(can_receivers "$1")
  # Line-buffered, so a check can poll the file while the bus runs.
  # -d: candump writes a DROPCOUNT line when its socket overflowed (canlog
  # then refuses to judge the last frames); -r: a 4 MiB receive buffer, so a
  # candump starved by the real-time threads of an emulated guest can catch up.
  # The buffer alone was not enough: in a 69 s daemon run on the one emulated
  # CPU candump dropped 2940 of 23190 frames, its process starved by the
  # daemon's SCHED_FIFO threads (priorities up to 80). So the recorder runs at
  # SCHED_FIFO 90, above them: it does little work per frame, and a test's
  # recording must not depend on how long the run lasted.
  chrt -f 90 stdbuf -oL candump -L -d -r 4194304 "$1" >"$2" & kt_candump_pid=$! kt_candump_iface=$1 kt_candump_file=$2
  if ! wait_for 20 bash -c "[[ \$(cat /proc/net/can/rcvlist_* 2>/dev/null | grep -c ' $1 ') -gt $before ]]"; then
    echo "candump_start: no new CAN receiver on $1 within 20 s; continuing"
  fi
}
candump_stop() {
  cansend "$kt_candump_iface" "$kt_sentinel#"
  wait_for 20 grep -q " $kt_sentinel#" "$kt_candump_file" ||
    echo "candump_stop: the sentinel frame did not reach the recording within 20 s"
  kill -INT "$kt_candump_pid" 2>/dev/null; wait "$kt_candump_pid" 2>/dev/null
  sed -i "/ $kt_sentinel#/d" "$kt_candump_file"
  return 0
}
# can_receivers IFACE: raw CAN receivers the kernel has registered on IFACE.
can_receivers() { cat /proc/net/can/rcvlist_* 2>/dev/null | grep -c " $1 "; }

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

# drive_sim_start LOG NODE... : followd-drive-sim as its own process on
# vcan0 with one simulated drive per node id (the first one gets the fault
# SIGUSR1 injects); sets sim_pid. It runs under SCHED_FIFO 90: real drives are
# hardware of their own that the master's CPU load cannot stall, but here
# they share the guest's one emulated CPU. At normal priority the simulator
# went silent for 600 ms in the middle of a bench run (measured on the bus:
# no TPDO, no heartbeat), and the master rightly faulted on stale feedback;
# at FIFO 50 it was still starved under `followd run` (capture thread FIFO 60,
# servo FIFO 80): TPDO gaps up to 488 ms, the daemon latched E-STOP 1.6 s
# after start. 90 is above every followd thread.
drive_sim_start() {
  local log=$1 n args=(); shift
  for n in "$@"; do args+=(--node "$n"); done
  chrt -f 90 "$KT_BIN/followd-drive-sim" --can vcan0 "${args[@]}" >"$log" 2>&1 &
  sim_pid=$!
  sleep 0.5
  kill -0 "$sim_pid" 2>/dev/null || { cat "$log"; return 1; }
}
