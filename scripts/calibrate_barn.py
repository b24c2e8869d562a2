#!/usr/bin/env python3
"""Calibrates the simulator's free physical assumptions against Gazebo's
published DWA runs (issue 22): runs pathlab's `dwa` on BARN's calibration
worlds (../shared/data/barn-calibration, and only there) under each setting of
a small grid, compares with the published per-run file, and prints one line a
setting, sorted by the loss below.

loss = |success - published| + |collision - published| + |timeout - published|
       + |mean time / published mean time - 1|

Usage: scripts/calibrate_barn.py [--runs 3] [--pathlab target/release/pathlab]
       [--grid '{"command_latency": [0, 0.05], "velocity_lag": [0, 0.1]}']
"""
import argparse
import itertools
import json
import subprocess
import sys
import time

parser = argparse.ArgumentParser()
parser.add_argument("--runs", type=int, default=3)
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--pathlab", default="target/release/pathlab")
parser.add_argument("--dir", default="../shared/data/barn-calibration")
parser.add_argument(
    "--grid",
    default='{"command_latency": [0, 0.05, 0.1, 0.15], "velocity_lag": [0, 0.1, 0.2]}',
)
args = parser.parse_args()
grid = json.loads(args.grid)
names = list(grid)
rows = []
for values in itertools.product(*(grid[n] for n in names)):
    sim = dict(zip(names, values))
    started = time.time()
    out = subprocess.run(
        [
            args.pathlab, "benchmark", "barn", args.dir, "--robot", "jackal",
            "--planners", "dwa", "--runs", str(args.runs), "--seed", str(args.seed),
            "--params", json.dumps({"sim": sim}),
            "--compare", f"{args.dir}/results/dwa.txt", "--json",
        ],
        check=True, capture_output=True, text=True,
    ).stdout
    c = json.loads(out)["comparisons"][0]
    ours, theirs = c["overall"]["pathlab"], c["overall"]["published"]
    time_gap = (ours["mean_time_s"] or 0) / theirs["mean_time_s"] - 1
    loss = sum(abs(ours[k] - theirs[k]) for k in ("success", "collision", "timeout")) + abs(time_gap)
    row = (loss, sim, ours, c["success_rank"]["rho"], c["time_rank"]["rho"], time.time() - started)
    rows.append(row)
    print(
        f"{json.dumps(sim):<50} success {ours['success']:.3f} collision {ours['collision']:.3f} "
        f"timeout {ours['timeout']:.3f} time {ours['mean_time_s'] or 0:.1f} s "
        f"rho(success) {row[3] if row[3] is None else round(row[3], 3)} "
        f"rho(time) {row[4] if row[4] is None else round(row[4], 3)} loss {loss:.3f} ({row[5]:.0f} s)",
        flush=True,
    )
print("\nsorted by loss:")
for loss, sim, ours, rs, rt, _ in sorted(rows, key=lambda r: r[0]):
    print(f"  {loss:.3f}  {json.dumps(sim)}")
print(f"published: {json.dumps(theirs)}", file=sys.stderr)
