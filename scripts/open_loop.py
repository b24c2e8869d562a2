#!/usr/bin/env python3
"""The same command sequences through pathlab's simulated Jackal and MuJoCo's.

    scripts/open_loop.py [--dwa FILE] [--pathlab-example BIN] [--markdown]

Each sequence (steps, in-place turns at several rates, arcs, reversing, a stop
from full speed, and with --dwa the commands the DWA gave the wheels in a
calibration world, as `mujoco_barn.py --record` writes them) goes once
through `examples/open_loop.rs` (pathlab's `sim::base` and `sim::robot`, each
profile without its command latency) and once through
`mujoco_barn.Jackal.drive` (the diff-drive controller and MuJoCo's physics),
both from rest at the origin, one command a control period of pathlab's
Jackal (0.05 s), pathlab's robot with its kinematics (`jackal_kinematic`),
as BARN's profile (`jackal`: the skid-steer dynamics of core/src/sim/dynamics.rs
at the wheels' 0.5 with a friction circle, the laser's mass), and that with
ODE's friction box (`"friction": "box"`), MuJoCo's with the cone of --cone. The table
gives, after 1, 2 and 5 s and at the sequence's end, how far each pathlab robot
is from MuJoCo's and how far apart their headings (turns counted in full).
"""

import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mujoco_barn  # noqa: E402

REPO = mujoco_barn.REPO
DT = 0.05
HORIZONS = (1.0, 2.0, 5.0)  # and the sequence's end


def constant(v, w, seconds=5.0):
    return [[v, w]] * round(seconds / DT)


def sequences(dwa_file):
    seqs = {
        "step to 0.5 m/s": constant(0.5, 0.0),
        "step to 2 m/s": constant(2.0, 0.0),
        "reverse at 0.5 m/s": constant(-0.5, 0.0),
        "turn in place at 0.5 rad/s": constant(0.0, 0.5),
        "turn in place at 1.57 rad/s": constant(0.0, 1.57),
        "turn in place at 4 rad/s": constant(0.0, 4.0),
        "arc 0.5 m/s, 0.5 rad/s": constant(0.5, 0.5),
        "arc 1 m/s, 1 rad/s": constant(1.0, 1.0),
        "arc 2 m/s, 1 rad/s": constant(2.0, 1.0),
        "2 m/s for 1 s, then stop": constant(2.0, 0.0, 1.0) + constant(0.0, 0.0, 4.0),
    }
    if dwa_file:
        with open(dwa_file) as f:
            rec = json.load(f)
        if abs(rec["dt"] - DT) > 1e-9:
            sys.exit(f"{dwa_file}: recorded at {rec['dt']} s a period, not {DT}")
        seqs[f"{rec['planner']}'s commands in {rec['world']}"] = rec["commands"]
    return seqs


def pathlab_poses(binary, commands, robot, sim=None, creep=None):
    sim = {"command_latency": 0.0, **(sim or {})}
    if creep is not None:
        sim["creep_speed"] = creep
    seq = {"robot": robot, "dt": DT, "sim": sim, "commands": commands}
    out = subprocess.run([binary], input=json.dumps(seq), capture_output=True, text=True, check=True)
    return [p[1:] for p in json.loads(out.stdout)]


def mujoco_poses(commands, timestep, cone):
    world = {"start": [0.0, 0.0], "goal": [1.0, 0.0], "obstacles": [], "walls": []}
    scan = {"angles": np.zeros(1), "range_max": 10.0, "noise": 0.0}
    jackal = mujoco_barn.Jackal(world, timestep, scan, 1, cone)
    poses = []
    for v, w in commands:
        jackal.drive(v, w, DT)
        poses.append(list(jackal.pose()))
    return poses


def unwrapped(poses):
    """The poses with their headings made continuous (turns counted in full)."""
    th = np.unwrap([q[2] for q in poses])
    return [[q[0], q[1], t] for q, t in zip(poses, th)]


# pathlab's robots: the kinematic Jackal, BARN's profile (the dynamics with a
# friction circle, the laser's mass), and it with ODE's friction box.
MODELS = (
    ("kinematics (jackal_kinematic)", "jackal_kinematic", {}),
    ("BARN's profile (jackal: friction circle)", "jackal", {}),
    ("jackal with ODE's friction box", "jackal", {"friction": "box"}),
)


def turn_rate(poses, commands):
    """An in-place turn's rate from 1 s to its end, over the rate asked."""
    v, w = commands[-1]
    if v != 0.0 or w == 0.0 or any(c != commands[0] for c in commands):
        return None
    k0 = round(1.0 / DT) - 1
    return (poses[-1][2] - poses[k0][2]) / ((len(poses) - 1 - k0) * DT) / w


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dwa", help="a command record from mujoco_barn.py --record")
    ap.add_argument("--pathlab-example", default=os.path.join(REPO, "target/release/examples/open_loop"),
                    help="the open_loop example (cargo build --release --example open_loop)")
    ap.add_argument("--timestep", type=float, default=0.001)
    ap.add_argument("--cone", choices=("pyramidal", "elliptic"), default="pyramidal",
                    help="MuJoCo's friction cone")
    ap.add_argument("--creep", type=float, help="sim.creep_speed for the dynamics (default: the profile's)")
    a = ap.parse_args()
    if not os.path.exists(a.pathlab_example):
        sys.exit(f"{a.pathlab_example} is absent: cargo build --release --example open_loop")
    cols = " | ".join(f"{h:g} s" for h in HORIZONS) + " | end"
    print(f"MuJoCo's cone: {a.cone}\n")
    print(f"| sequence | model | {cols} | at its end (x, y, θ); MuJoCo's | in-place turn rate, of asked |")
    print("|---|---|" + "---|" * (len(HORIZONS) + 1) + "---|---|")
    fmt = lambda q: f"{q[0]:.2f}, {q[1]:.2f}, {q[2]:.2f}"
    for name, commands in sequences(a.dwa).items():
        m = unwrapped(mujoco_poses(commands, a.timestep, a.cone))
        ends = [round(h / DT) - 1 for h in HORIZONS] + [len(commands) - 1]
        for i, (model, robot, sim) in enumerate(MODELS):
            p = unwrapped(pathlab_poses(a.pathlab_example, commands, robot, sim, a.creep))
            cells = []
            for k in ends:
                d = math.dist(p[k][:2], m[k][:2])
                cells.append(f"{d:.2f} m, {math.degrees(abs(p[k][2] - m[k][2])):.0f}°")
            last = i == len(MODELS) - 1
            end = fmt(p[-1]) + ("; " + fmt(m[-1]) if last else "")
            rates = turn_rate(p, commands)
            rate = "" if rates is None else f"{100 * rates:.1f}%"
            if last and rates is not None:
                rate += f"; MuJoCo {100 * turn_rate(m, commands):.1f}%"
            label = f"{name} ({len(commands) * DT:g} s)" if i == 0 else ""
            print(f"| {label} | {model} | {' | '.join(cells)} | {end} | {rate} |")


if __name__ == "__main__":
    main()
