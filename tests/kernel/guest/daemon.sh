# SPDX-License-Identifier: Apache-2.0
# guest/daemon.sh BIN_DIR: the daemon on real kernel devices. `followd run`
# with the V4L2 camera on vivid and the CANopen drives on vcan0 (the CiA 402
# simulator as a separate process) runs a few seconds, then gets SIGTERM: it
# must exit 0, and its last frames on the bus must command zero velocity and
# disable the drives (candump recording).
source "$(dirname "$0")/lib.sh"
export KT_BIN=$1
canlog="python3 $(dirname "$0")/canlog.py"

check "ip link add vcan0 type vcan" vcan_up vcan0
dev=$(vivid_load) && pass "vivid capture node $dev" || fail "vivid did not load"

# vivid offers no MJPEG (see kernel_smoke), so the daemon captures YUYV.
cfg=$KT_OUT/followd.toml
cat >"$cfg" <<TOML
[camera.source]
backend = "v4l2"
device = "${dev:-/dev/video0}"
pixel_format = "YUYV"
width_px = 640
height_px = 480
fps = 25.0

[drive]
backend = "canopen"

[range]
backend = "sim"

[daemon]
control_socket = "/run/followd-control.sock"

TOML
# [drive.canopen] on vcan0 with the timing scaled for qemu TCG (see there).
cat "$(dirname "$0")/vcan0-emulated.toml" >>"$cfg"
check "daemon config accepted (followd --check-config)" "$KT_BIN/followd" --check-config "$cfg"
left=$(canopen_setting left_node_id --config "$cfg") right=$(canopen_setting right_node_id --config "$cfg")
master=$(canopen_setting master_node_id --config "$cfg")
ids=(--nodes "$left,$right" --master "$master")
echo "config: drives $left,$right, master $master"

candump_start vcan0 "$KT_OUT/daemon.candump"
check "followd-drive-sim running on vcan0" drive_sim_start "$KT_OUT/drive-sim.log" "$left" "$right"

"$KT_BIN/followd" run --config "$cfg" >"$KT_OUT/followd-run.log" 2>&1 &
daemon_pid=$!
# Up = the daemon logged "ready" (memory locked, devices configured, threads
# started). Under TCG emulation that wait is the emulator's speed, not the
# daemon's: mlockall alone, which faults in every mapped page (OpenCV's
# libraries too), took 61 s once at host load 5 (the master's first frame
# 61.7 s after the drives' boot-up, the log's first line "mlockall: memory
# locked" 0.1 s before it), against a few seconds when quiet. So up to 180 s
# for that, with the elapsed time printed so a slow start is visible.
up_wait_start=$SECONDS
if wait_for 180 grep -q '\] ready:' "$KT_OUT/followd-run.log"; then
  pass "daemon ready (after $((SECONDS - up_wait_start)) s)"
else
  fail "daemon not ready within 180 s"
fi
# Running = the drives were brought to Operation Enabled by the daemon (NMT
# boot-up and the CiA 402 state walk). The daemon does that within a second of
# "ready" (the recording: status 0x0637 0.3 s after its first NMT frame), but
# this check itself is slow here: canlog.py re-reads the growing recording, on
# the one emulated CPU the daemon's SCHED_FIFO threads share, and once took
# 55 s to see it (host load 4). So 120 s; the elapsed time is printed.
enable_wait_start=$SECONDS
if wait_for 120 $canlog enabled "$KT_OUT/daemon.candump" "${ids[@]}"; then
  pass "daemon brought the drives to Operation Enabled (seen after $((SECONDS - enable_wait_start)) s)"
else
  fail "drives never reached Operation Enabled under the daemon within 120 s of ready"
fi
sleep 3
check "daemon still running after ~3 s" kill -0 "$daemon_pid"
# Healthy until the signal: a drive fault or bus error before it would make
# the shutdown check below pass for the wrong reason (a latched E-STOP
# stops the drives too).
check "no E-STOP while running (followd run log)" bash -c "! grep -q 'E-STOP' '$KT_OUT/followd-run.log'"
kill -TERM "$daemon_pid"
# SIGTERM: zero command, wait for the drives or their time-out, deactivate.
if wait_for 15 bash -c "! kill -0 $daemon_pid 2>/dev/null"; then
  wait "$daemon_pid"; rc=$?
  check "daemon exits 0 on SIGTERM (got $rc)" test "$rc" -eq 0
else
  fail "daemon still running 15 s after SIGTERM"; kill -KILL "$daemon_pid"
fi
check "shutdown: the drives confirmed rest (followd run log)" \
  bash -c "! grep -q 'did not confirm rest' '$KT_OUT/followd-run.log'"
candump_stop
kill -TERM "$sim_pid" 2>/dev/null; wait "$sim_pid" 2>/dev/null
echo "--- followd run log (last 40 lines)"; tail -n 40 "$KT_OUT/followd-run.log"
echo "--- bus ($(wc -l <"$KT_OUT/daemon.candump") frames)"
check "after SIGTERM: last commands are zero velocity and disable the drives" \
  $canlog final-stop "$KT_OUT/daemon.candump" "${ids[@]}"
finish
