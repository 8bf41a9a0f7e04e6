# SPDX-License-Identifier: Apache-2.0
# guest/can_bench.sh BIN_DIR: `followd bench --drive canopen --can vcan0`
# against the CiA 402 drive simulator running as a separate process on the
# same vcan bus, recorded with candump. Then the master is killed (SIGKILL,
# so it sends nothing more) while the drives move: they must stop on their
# own within their heartbeat consumer time-out.
source "$(dirname "$0")/lib.sh"
export KT_BIN=$1
canlog="python3 $(dirname "$0")/canlog.py"
left=$(canopen_setting left_node_id) right=$(canopen_setting right_node_id)
master=$(canopen_setting master_node_id) hb_timeout=$(canopen_setting drive_heartbeat_timeout_ms)
echo "config: drives $left,$right, master $master, drives' heartbeat consumer time-out ${hb_timeout} ms"
ids=(--nodes "$left,$right" --master "$master")

check "ip link add vcan0 type vcan" vcan_up vcan0

sim_start() {  # sim_start LOG: the drive simulator as its own process
  "$KT_BIN/followd-drive-sim" --can vcan0 --nodes "$left,$right" >"$1" 2>&1 &
  sim_pid=$!
  sleep 0.5
  kill -0 "$sim_pid" 2>/dev/null || { cat "$1"; return 1; }
}
sim_stop() {
  kill -0 "$sim_pid" 2>/dev/null || { echo "drive simulator died early:"; return 1; }
  kill -TERM "$sim_pid"; wait "$sim_pid" 2>/dev/null; return 0
}

# --- 1. the bench: bring-up, motion profile, fault scenarios --------------
candump_start vcan0 "$KT_OUT/bench.candump"
check "followd-drive-sim started on vcan0" sim_start "$KT_OUT/drive-sim-bench.log"
echo "--- followd bench"
timeout 180 "$KT_BIN/followd" bench --drive canopen --can vcan0 --json "$KT_OUT/bench.json"
rc=$?
echo "--- followd bench exited $rc"
check "followd bench exits 0 (every scenario passed)" test "$rc" -eq 0
check "drive simulator survived the bench" sim_stop
candump_stop
echo "--- drive simulator log"; tail -n 30 "$KT_OUT/drive-sim-bench.log"
echo "--- bench report"; cat "$KT_OUT/bench.json" 2>/dev/null; echo
check "bench report: scenarios present and all passed" python3 - "$KT_OUT/bench.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
results = []
def walk(x, path):
    if isinstance(x, dict):
        if isinstance(x.get('pass'), bool):
            results.append((path + '/' + str(x.get('name', '')), x['pass']))
        for k, v in x.items():
            walk(v, path + '/' + k)
    elif isinstance(x, list):
        for i, v in enumerate(x):
            walk(v, f'{path}[{i}]')
walk(r, '')
for p, ok in results:
    print(('  pass ' if ok else '  FAIL ') + p)
sys.exit(0 if results and all(ok for _, ok in results) else 1)
PY
echo "--- bus during the bench ($(wc -l <"$KT_OUT/bench.candump") frames)"
check "bus: NMT, SDO, PDO and heartbeat frames as CANopen requires" \
  $canlog frames "$KT_OUT/bench.candump" "${ids[@]}"

# --- 2. master killed mid-motion --------------------------------------------
candump_start vcan0 "$KT_OUT/kill.candump"
check "followd-drive-sim restarted" sim_start "$KT_OUT/drive-sim-kill.log"
"$KT_BIN/followd" bench --drive canopen --can vcan0 --json "$KT_OUT/bench-killed.json" \
  >"$KT_OUT/bench-killed.log" 2>&1 &
bench_pid=$!
if wait_for 60 $canlog moving "$KT_OUT/kill.candump" "${ids[@]}"; then
  kill -KILL "$bench_pid"; wait "$bench_pid" 2>/dev/null
  pass "drives moving under the master; master killed with SIGKILL"
  # Give the drives their time-out, their ramp and a margin, then look.
  sleep $(( hb_timeout / 1000 + 2 ))
  check "drive simulator still running after the master died" kill -0 "$sim_pid"
  candump_stop
  check "drives stop on their own within the heartbeat time-out" \
    $canlog master-loss "$KT_OUT/kill.candump" "${ids[@]}" --timeout-ms "$hb_timeout"
else
  kill -KILL "$bench_pid" 2>/dev/null; candump_stop
  fail "drives never moved under the second bench run (log below)"
  tail -n 20 "$KT_OUT/bench-killed.log"
fi
sim_stop >/dev/null
finish
