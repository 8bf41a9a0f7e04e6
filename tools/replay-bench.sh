#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Latency benchmark (not a test): `followd replay --realtime` of every
# sequence in a data folder at 30 FPS on the threaded pipeline, the init box
# from the first ground-truth line (OTB 1-based -> 0-based). Prints one line
# per sequence and the pooled figures; the per-run summaries stay in OUT.
# Usage: tools/replay-bench.sh [DATA_DIR] [OUT_DIR] [BUILD_DIR]
set -euo pipefail
data=${1:-../shared/data}
out=${2:-build/replay-bench}
build=${3:-build}
mkdir -p "$out"
printf '%-18s %7s %7s %9s %9s %9s %9s %8s\n' sequence frames dropped lat_p50 lat_p99 lat_max jit_p99 overruns
for seq in "$data"/*/; do
  name=$(basename "$seq")
  gt="$seq/groundtruth_rect.txt"
  [[ -f $gt && -d $seq/img ]] || continue
  init=$(head -1 "$gt" | tr '\t ' ',,' | awk -F, '{printf "%g,%g,%g,%g", $1-1, $2-1, $3, $4}')
  "$build/bin/followd" --log-level warn replay "$seq" --init "$init" --realtime --fps 30 \
    --out "$out/$name.jsonl" --summary "$out/$name.json" 2>"$out/$name.err"
  python3 - "$out/$name.json" "$name" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
l, j = s["capture_to_command_ms"], s["servo_jitter_ms"]
print(f'{sys.argv[2]:<18} {s["frames_processed"]:>7} {s["frames_dropped"]:>7} {l["p50"]:>9.2f} {l["p99"]:>9.2f} {l["max"]:>9.2f} {j["p99"]:>9.3f} {s["servo_overruns"]:>8}')
PY
done
