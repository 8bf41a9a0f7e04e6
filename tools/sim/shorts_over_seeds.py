#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Runs short scenarios over several seeds and prints a Markdown table.

One simulated run's % in band moves with the noise realisation (session 9:
up to 14 points on quick); `followd sim --seeds N` runs a scenario with one
noise stream per source (each range sensor, wheel slip, camera shake) for
seeds 1..N. This runs it for each scenario, keeps the JSON, and tables
within_band per seed with mean / min / max, lost / recovered, collisions
and distractor frames summed over the seeds, and another run per scenario
(e.g. an earlier binary's) when its JSON is given with --default-dir.
--args passes options to followd before `sim` (e.g. another config), so a
variant runs over the same seeds as the defaults.

  python3 tools/sim/shorts_over_seeds.py --followd build/bin/followd --seeds 5 --out /tmp/shorts
  python3 tools/sim/shorts_over_seeds.py --args "-c /tmp/drive_on.toml" --seeds 2 --out /tmp/on corner pillar
"""
import argparse
import json
import os
import shlex
import subprocess
import sys

SHORTS = ["quick", "straight", "square", "stop_and_go", "pillar", "corner", "crossing", "lookalike",
          "lighting", "gone"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--followd", default="build/bin/followd")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--out", required=True, help="directory for the per-scenario JSON")
    ap.add_argument("--default-dir", help="directory holding NAME.json of the default (no --seed) runs")
    ap.add_argument("--args", default="", help="options for followd before `sim`, e.g. \"-c X.toml\"")
    ap.add_argument("--table-only", action="store_true", help="table the JSON already in --out")
    ap.add_argument("scenarios", nargs="*", default=SHORTS)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for name in a.scenarios:
        path = os.path.join(a.out, f"{name}.json")
        if not a.table_only:
            subprocess.run([a.followd, *shlex.split(a.args), "sim", "--scenario", name, "--seeds", str(a.seeds), "--seed", "1",
                            "--json", path, "--quiet"], check=True, stdout=subprocess.DEVNULL)
        with open(path) as f:
            r = json.load(f)
        runs = r["runs"]
        default = ""
        if a.default_dir and os.path.exists(os.path.join(a.default_dir, f"{name}.json")):
            with open(os.path.join(a.default_dir, f"{name}.json")) as f:
                default = f"{100 * json.load(f)['within_band']:.1f}"
        per_seed = " / ".join(f"{100 * m['within_band']:.1f}" for m in runs)
        w = r["within_band"]
        lost = sum(m["lost_events"] for m in runs)
        rec = sum(m["recovered_events"] for m in runs)
        finals = ",".join(sorted({m["final_state"] for m in runs}))
        least = min(m["min_clearance_obstacles_m"] for m in runs)
        rows.append(f"| {name} | {default} | {per_seed} | {100 * w['mean']:.1f} | {100 * w['min']:.1f} | "
                    f"{100 * w['max']:.1f} | {lost}/{rec} | {r['collisions']} | {r['distractor_frames']} | "
                    f"{least:.3f} | {finals} |")
        print(rows[-1], file=sys.stderr, flush=True)
    seeds = " / ".join(str(s) for s in r["seeds"])
    print(f"| scenario | default run | % in band, seeds {seeds} | mean | min | max | lost/rec (all seeds) "
          f"| collisions | distractor frames | least obstacle clearance m | final states |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        print(row)


if __name__ == "__main__":
    main()
