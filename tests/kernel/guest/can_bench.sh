# SPDX-License-Identifier: Apache-2.0
# guest/can_bench.sh BIN_DIR: `followd bench --drive canopen --can vcan0`
# against the CiA 402 drive simulator running as a separate process on the
# same vcan bus, recorded with candump. Then the master is killed (SIGKILL,
# so it sends nothing more) while the drives move: they must stop on their
# own within their heartbeat consumer time-out.
source "$(dirname "$0")/lib.sh"
export KT_BIN=$1
canlog="python3 $(dirname "$0")/canlog.py"
cfg=$(dirname "$0")/vcan0-emulated.toml   # timing scaled for qemu TCG (see there)
followd=("$KT_BIN/followd" --config "$cfg")
left=$(canopen_setting left_node_id --config "$cfg") right=$(canopen_setting right_node_id --config "$cfg")
master=$(canopen_setting master_node_id --config "$cfg")
hb_timeout=$(canopen_setting drive_heartbeat_timeout_ms --config "$cfg")
echo "config: drives $left,$right, master $master, drives' heartbeat consumer time-out ${hb_timeout} ms"
ids=(--nodes "$left,$right" --master "$master")
check "node ids and time-out read from followd --print-config" \
  test -n "$left" -a -n "$right" -a -n "$master" -a -n "$hb_timeout"

check "ip link add vcan0 type vcan" vcan_up vcan0

sim_start() { drive_sim_start "$1" "$left" "$right"; }  # sim_start LOG
sim_stop() {
  kill -0 "$sim_pid" 2>/dev/null || { echo "drive simulator died early:"; return 1; }
  kill -TERM "$sim_pid"; wait "$sim_pid" 2>/dev/null; return 0
}

# --- 1. the bench: bring-up, motion profile, fault scenarios --------------
candump_start vcan0 "$KT_OUT/bench.candump"
check "followd-drive-sim started on vcan0" sim_start "$KT_OUT/drive-sim-bench.log"
echo "--- followd bench"
# drive_fault: the bench makes the simulator fault its first node (the left
# drive) through its SIGUSR1 hook, as a relay or a test button would on a
# real bench; the bench sees only what comes over the bus (EMCY, statusword).
timeout 180 "${followd[@]}" bench --drive canopen --can vcan0 --json "$KT_OUT/bench.json" \
  --fault-command "kill -USR1 $sim_pid"
rc=$?
echo "--- followd bench exited $rc"
check "followd bench exits 0 (every scenario passed)" test "$rc" -eq 0
check "drive simulator survived the bench" sim_stop
candump_stop
echo "--- drive simulator log"; tail -n 30 "$KT_OUT/drive-sim-bench.log"
echo "--- bench report (first 6 kB)"; head -c 6000 "$KT_OUT/bench.json" 2>/dev/null; echo
# Report layout (src/app/bench/bench_runner.cpp): {"pass", "scenarios": [{"name",
# "pass", "skipped"?, "detail"?}]}. Every scenario must have run (none
# skipped) and passed.
check "bench report: every scenario ran and passed" python3 - "$KT_OUT/bench.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
got = {s.get('name'): s for s in r.get('scenarios', [])}
for s in r.get('scenarios', []):
    tag = 'skip' if s.get('skipped') else ('pass' if s.get('pass') else 'FAIL')
    print(f"  {tag} {s.get('name')}: {s.get('detail', '')}")
ok = r.get('pass') is True
for name in ('bring_up', 'motion_profile', 'drive_fault', 'bus_silence', 'master_stopped', 'final_stop'):
    s = got.get(name)
    if s is None or s.get('skipped') or s.get('pass') is not True:
        print(f'  missing, skipped or failed: {name}')
        ok = False
sys.exit(0 if ok else 1)
PY
echo "--- bus during the bench ($(wc -l <"$KT_OUT/bench.candump") frames)"
check "bus: NMT, SDO, PDO and heartbeat frames as CANopen requires" \
  $canlog frames "$KT_OUT/bench.candump" "${ids[@]}"
# The bench commands as the daemon's servo loop does: at most one velocity
# command per servo period (it used to send one every 2 ms while waiting).
period_ms=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["command_period_ms"])' \
  "$KT_OUT/bench.json" 2>/dev/null)
check "bus: velocity commands at the servo rate (period ${period_ms:-unknown} ms, from the report)" \
  $canlog command-rate "$KT_OUT/bench.candump" "${ids[@]}" --period-ms "${period_ms:-0}"

# --- 2. master killed mid-motion --------------------------------------------
candump_start vcan0 "$KT_OUT/kill.candump"
check "followd-drive-sim restarted" sim_start "$KT_OUT/drive-sim-kill.log"
"${followd[@]}" bench --drive canopen --can vcan0 --json "$KT_OUT/bench-killed.json" \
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
