#!/usr/bin/env python3
"""Prints the grid benchmark medians as a Markdown table, with ratios.

Run `cargo bench --bench grid` first; this reads criterion's
target/criterion/<group>/<impl>/<algo>/new/estimates.json. Ratios are against our
A* in the same group (below 1 means faster than our A*).
"""
import json
import pathlib
import sys

root = pathlib.Path(__file__).resolve().parent.parent / "target" / "criterion"
rows = ["pathlab/astar", "pathlab/fringe", "pathlab/fringe-classic", "pathlab/dstar-lite", "pathlab/jps",
        "pathfinding/astar", "pathfinding/fringe"]
groups = ["arena", "random1000"]


def median_ms(group, row):
    f = root / group / row / "new" / "estimates.json"
    if not f.exists():
        return None
    return json.loads(f.read_text())["median"]["point_estimate"] / 1e6


med = {(g, r): median_ms(g, r) for g in groups for r in rows}
if all(v is None for v in med.values()):
    sys.exit("no criterion results: run `cargo bench --bench grid` first")
print("| search | " + " | ".join(f"{g} median (ms) | vs our A*" for g in groups) + " |")
print("|---|" + "---:|---:|" * len(groups))
for r in rows:
    cells = []
    for g in groups:
        v, base = med[(g, r)], med[(g, "pathlab/astar")]
        cells += ["-", "-"] if v is None else [f"{v:.2f}", f"{v / base:.2f}x" if base else "-"]
    print(f"| {r} | " + " | ".join(cells) + " |")
