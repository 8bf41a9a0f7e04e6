# SPDX-License-Identifier: Apache-2.0
# guest/v4l2_probe.sh BIN_DIR: followd's V4L2 backend (through
# followd-v4l2-probe) on the vivid virtual camera: a plain 640x480 YUYV
# capture, MJPEG (vivid has none: must be refused at configure), the
# newest-frame policy across a 2 s stall of the consumer, and recovery when
# vivid disappears mid-stream and comes back.
source "$(dirname "$0")/lib.sh"
probe=$1/followd-v4l2-probe
report="python3 $(dirname "$0")/v4l2report.py"
fps=25 buffers=4

load() {  # vivid with one instance; prints the capture node
  dev=$(vivid_load n_devs=1) && echo "vivid capture node $dev"
}
check "modprobe vivid" load
streaming() {  # streaming NAME: the probe NAME has handed out 10 frames
  grep -q '^frame 10 ' "$KT_OUT/$1.log" 2>/dev/null
}
run_probe() {  # run_probe NAME ARGS...: probe into $KT_OUT/NAME.{json,log}
  local name=$1; shift
  ${exec_probe:+exec} stdbuf -oL "$probe" --device "$dev" --size 640x480 --fps $fps --buffers $buffers \
    --json "$KT_OUT/$name.json" "$@" >"$KT_OUT/$name.log" 2>&1
}
probe_bg() {  # probe_bg NAME ARGS...: run_probe in the background; $pid is the probe's
  (exec_probe=1 run_probe "$@") & pid=$!
}

echo "--- 1. capture: 40 frames YUYV 640x480 at $fps fps"
run_probe capture --format YUYV --frames 40 --deadline-s 60
echo "probe exit $?"; grep -v '^frame ' "$KT_OUT/capture.log"
check "YUYV capture report" $report capture "$KT_OUT/capture.json" --frames 40

echo "--- 2. MJPEG"
if v4l2-ctl -d "$dev" --list-formats | grep -q "'MJPG'"; then
  run_probe mjpeg --format MJPG --frames 30 --deadline-s 60
  check "MJPG capture report" $report capture "$KT_OUT/mjpeg.json" --frames 30
else
  # vivid offers no compressed format; the backend must say so at start-up.
  run_probe mjpeg --format MJPG --frames 30 --deadline-s 20; rc=$?
  cat "$KT_OUT/mjpeg.log"
  check "MJPG refused at configure (exit 2, got $rc): vivid has no MJPG" test "$rc" -eq 2
  check "the refusal names the format" grep -qi 'mjp' "$KT_OUT/mjpeg.log"
fi

echo "--- 3. newest-frame policy: consumer stalled 2 s (SIGSTOP) mid-stream"
probe_bg newest --format YUYV --frames 50 --deadline-s 60
# Start-up (loading OpenCV over 9p) takes seconds here: stall only once streaming.
check "probe streaming before the stall" wait_for 60 streaming newest
kill -STOP $pid; sleep 2; kill -CONT $pid
wait $pid; echo "probe exit $?"; grep -v '^frame ' "$KT_OUT/newest.log"
check "newest-frame report" $report newest "$KT_OUT/newest.json" --frames 50 --pause-s 2 --buffers $buffers

echo "--- 4. unplug: vivid unbound and unloaded mid-stream, then loaded again"
probe_bg unplug --format YUYV --frames 60 --deadline-s 90 --retry-ms 100
check "probe streaming before the unplug" wait_for 60 streaming unplug
# rmmod alone is refused while a stream is open ("in use"); unbinding the
# platform device is the unplug: the nodes vanish under the open stream.
check "vivid.0 unbound mid-stream" bash -c 'echo vivid.0 >/sys/bus/platform/drivers/vivid/unbind'
check "rmmod vivid once the backend let go of the lost device" wait_for 10 rmmod vivid
sleep 1
check "modprobe vivid again" modprobe vivid n_devs=1
wait $pid; echo "probe exit $?"; grep -v '^frame ' "$KT_OUT/unplug.log"
check "unplug recovery report" $report unplug "$KT_OUT/unplug.json" --frames 60
finish
