# SPDX-License-Identifier: Apache-2.0
# Guest smoke test with the distribution's tools only (can-utils, v4l2-ctl):
# proves the boot, the 9p shares, module auto-loading through the
# modprobe-host wrapper, SocketCAN on vcan and V4L2 capture from vivid.
source "$(dirname "$0")/lib.sh"

check "host root is read-only in the guest" bash -c '! touch /usr/.kt-write-probe 2>/dev/null'
check "build dir is writable at its host path" touch "$KT_SHARED/kernel/.kt-write-probe"
check "kernel module loader is the modprobe-host wrapper" \
  grep -qx /bin/modprobe-host /proc/sys/kernel/modprobe
check "vcan is not preloaded" bash -c '! grep -q "^vcan " /proc/modules'
check "ip link add type vcan auto-loads vcan" vcan_up vcan0
check "vcan module now loaded" grep -q '^vcan ' /proc/modules

# Three frames through the real SocketCAN stack; candump -L is the format the
# project checks use.
candump_start vcan0 "$KT_OUT/smoke.candump"
cansend vcan0 000#8101          # NMT start node 1
cansend vcan0 601#4041600000000000
cansend vcan0 701#05
candump_stop
cat "$KT_OUT/smoke.candump"
check "candump saw NMT 000#8101" grep -q ' vcan0 000#8101$' "$KT_OUT/smoke.candump"
check "candump saw SDO 601#4041600000000000" grep -q ' vcan0 601#4041600000000000$' "$KT_OUT/smoke.candump"
check "candump saw heartbeat 701#05" grep -q ' vcan0 701#05$' "$KT_OUT/smoke.candump"
check "candump saw exactly 3 frames" test "$(wc -l <"$KT_OUT/smoke.candump")" -eq 3

if dev=$(vivid_load); then
  pass "modprobe vivid gives capture node $dev"
  v4l2-ctl -d "$dev" --info | head -5
  echo "vivid capture formats: $(v4l2-ctl -d "$dev" --list-formats | grep -c "\]: ")"
  # Pitfall: vivid's default rate at 640x480 is 5 fps; --set-parm=60 asks for
  # the highest it offers.
  check "30 YUYV 640x480 frames captured" v4l2-ctl -d "$dev" \
    --set-fmt-video=width=640,height=480,pixelformat=YUYV --set-parm=60 \
    --stream-mmap --stream-count=30 --stream-to="$KT_OUT/smoke.yuyv"
  bytes=$(stat -c %s "$KT_OUT/smoke.yuyv" 2>/dev/null || echo 0)
  # 640*480 pixels * 2 bytes (YUYV 4:2:2) * 30 frames = 18432000
  check "capture is 30 whole frames (18432000 bytes, got $bytes)" test "$bytes" -eq 18432000
  if v4l2-ctl -d "$dev" --list-formats | grep -q "'MJPG'"; then
    echo "vivid offers MJPG"
  else
    echo "NOTE: vivid offers no MJPG on this kernel (its format list above)"
  fi
  rm -f "$KT_OUT/smoke.yuyv"
else
  fail "modprobe vivid / no vivid capture node"
fi
finish
