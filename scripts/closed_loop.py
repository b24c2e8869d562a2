#!/usr/bin/env python3
"""BARN's per-world results side by side: pathlab's runs and per-run files.

    scripts/closed_loop.py DIR --run NAME=PATHLAB_JSON:PLANNER ... --file NAME=FILE ...
                           [--reference NAME] [--per-world]

DIR is a BARN directory (path_files/path_N.npy give each world's t_opt). A
`--run` is a planner's runs in `pathlab benchmark barn --json` output; a
`--file` is a per-run file in BARN's format (`world success collision timeout
time score`: Gazebo's published files, scripts/mujoco_barn.py's). Scores are
recomputed on the 2 t_opt scale from each run's time. Prints, for each source,
success, collision and timeout rates, the mean time of successes and the mean
score over the worlds all sources share, and the Spearman correlation of its
per-world success rate with each --reference's (default: the first source);
with --per-world, the per-world success rates too. Each `--pair A,B` prints
the difference of A's and B's success and collision rates with its 95%
interval (Newcombe's hybrid of the two Wilson intervals: a difference whose
interval holds 0 is one that these runs cannot tell from none).
"""

import argparse
import json
import math
import os
from collections import defaultdict

import numpy as np


def t_opt(directory, n):
    cells = np.load(os.path.join(directory, "path_files", f"path_{n}.npy"))
    points = [(-2.25, 3.0)] + [(x * 0.15 - 0.075 - 4.5, y * 0.15 + 0.075 + 5.0) for x, y in cells]
    points.append((-2.25, 13.0))
    return sum(math.dist(a, b) for a, b in zip(points, points[1:])) / 2.0


def score(success, t, topt):
    return topt / min(max(t, 2 * topt), 8 * topt) if success else 0.0


def from_file(path):
    runs = defaultdict(list)
    with open(path) as f:
        for line in f:
            fields = line.split()
            if len(fields) < 5:
                continue
            n, s, c, to, t = int(fields[0]), int(fields[1]), int(fields[2]), int(fields[3]), float(fields[4])
            runs[n].append((s == 1, c == 1, not (s == 1 or c == 1), t))
    return runs


def from_pathlab(path, planner):
    with open(path) as f:
        doc = json.load(f)
    runs = defaultdict(list)
    for r in doc["runs"]:
        if r["planner"] != planner:
            continue
        n = int(r["world"].split("_")[1])
        o = r["outcome"]
        runs[n].append((o == "reached", o == "collision", o not in ("reached", "collision"), r["time_s"]))
    return runs


def ranks(values):
    order = np.argsort(values, kind="stable")
    r = np.empty(len(values))
    v = np.asarray(values)[order]
    i = 0
    while i < len(v):
        j = i
        while j + 1 < len(v) and v[j + 1] == v[i]:
            j += 1
        r[order[i : j + 1]] = (i + j) / 2.0
        i = j + 1
    return r


def spearman(a, b):
    ra, rb = ranks(a), ranks(b)
    if ra.std() == 0 or rb.std() == 0:
        return float("nan")
    return float(np.corrcoef(ra, rb)[0, 1])


def wilson(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def difference(k1, n1, k2, n2):
    """p1 - p2 and Newcombe's (1998, method 10) 95% interval."""
    p1, p2 = k1 / n1, k2 / n2
    l1, u1 = wilson(k1, n1)
    l2, u2 = wilson(k2, n2)
    d = p1 - p2
    return d, d - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2), d + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--run", action="append", default=[], help="NAME=PATHLAB_JSON:PLANNER")
    ap.add_argument("--file", action="append", default=[], help="NAME=FILE")
    ap.add_argument("--reference", action="append", help="a source to correlate against (repeatable)")
    ap.add_argument("--per-world", action="store_true")
    ap.add_argument("--pair", action="append", default=[], help="A,B: the difference of two sources' rates")
    a = ap.parse_args()
    sources = {}
    for spec in a.run:
        name, rest = spec.split("=", 1)
        path, planner = rest.rsplit(":", 1)
        sources[name] = from_pathlab(path, planner)
    for spec in a.file:
        name, path = spec.split("=", 1)
        sources[name] = from_file(path)
    references = a.reference or [next(iter(sources))]
    worlds = sorted(set.intersection(*(set(r) for r in sources.values())))
    topt = {n: t_opt(a.dir, n) for n in worlds}
    per_world = {
        name: [sum(r[0] for r in runs[n]) / len(runs[n]) for n in worlds]
        for name, runs in sources.items()
    }
    against = " | ".join(f"Spearman vs {r}" for r in references)
    print(f"{len(worlds)} worlds; Spearman: of per-world success rates")
    print(f"| source | runs | success | collision | timeout | mean time (s) | mean score | {against} |")
    print("|---|---|---|---|---|---|---|" + "---|" * len(references))
    for name, runs in sources.items():
        all_runs = [(n, r) for n in worlds for r in runs[n]]
        k = len(all_runs)
        succ = [r for _, r in all_runs if r[0]]
        rate = lambda i: sum(1 for _, r in all_runs if r[i]) / k
        mean_time = sum(r[3] for r in succ) / len(succ) if succ else float("nan")
        mean_score = sum(score(r[0], r[3], topt[n]) for n, r in all_runs) / k
        rhos = " | ".join(
            "" if name == ref else f"{spearman(per_world[name], per_world[ref]):.2f}" for ref in references
        )
        print(f"| {name} | {k} | {rate(0):.3f} | {rate(1):.3f} | {rate(2):.3f} | {mean_time:.1f} | "
              f"{mean_score:.3f} | {rhos} |")
    for pair in a.pair:
        x, y = pair.split(",")
        if x not in sources or y not in sources:
            continue
        print()
        print(f"{x} less {y}:")
        for i, what in ((0, "success"), (1, "collision")):
            counts = []
            for name in (x, y):
                runs = [r for n in worlds for r in sources[name][n]]
                counts += [sum(1 for r in runs if r[i]), len(runs)]
            d, lo, hi = difference(*counts)
            inside = "within" if lo <= 0 <= hi else "outside"
            print(f"  {what}: {d:+.3f} [{lo:+.3f}, {hi:+.3f}] ({inside} the 95% interval of no difference)")
        print(f"  Spearman of per-world success: {spearman(per_world[x], per_world[y]):.2f}")
    if a.per_world:
        print()
        print("| world | " + " | ".join(sources) + " |")
        print("|---|" + "---|" * len(sources))
        for i, n in enumerate(worlds):
            print(f"| {n} | " + " | ".join(f"{per_world[s][i]:.1f}" for s in sources) + " |")


if __name__ == "__main__":
    main()
