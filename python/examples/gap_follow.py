#!/usr/bin/env python3
"""A gap-following planner of your own, scored on BARN's worlds beside pathlab's
`dwa` and `psofs-fast`, in one experiment (the book: "Your own planner").

    python3 python/examples/gap_follow.py BARN_DIR [--runs 10]

BARN_DIR holds worlds/world_N.world and path_files/path_N.npy. The planner
sees what any planner on the robot sees: the LiDAR's ranges, odometry's
pose and the goal. It prints BARN's score of each planner, the t-tests of
its path against dwa's, and the dashboard's page of the experiment.
"""

import argparse
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import pathlab

HALF_WIDTH = 0.26  # the Jackal's half width (0.215 m) and a margin
STOP_RANGE, SLOWING = 0.18, 1.5  # stopped with a return 0.18 m away, +1.5 m/s a metre beyond


def gap_follow(ep: pathlab.Episode, r: np.ndarray, angles: np.ndarray, memory: dict) -> tuple[float, float]:
    """The velocity toward the free direction nearest the goal's (and the last one chosen)."""
    ahead, left = ep.goal()
    theta = ep.pose()[2]
    last = math.remainder(memory.get("heading", theta) - theta, math.tau)
    goal_distance, goal_bearing = math.hypot(ahead, left), math.atan2(left, ahead)
    # How far the robot's width can go in each direction: to the first return
    # within its half width of the line (not one beside it already), less the
    # half chord there.
    if "sin" not in memory:  # The beams' angles to one another, once.
        d = angles[:, None] - angles[None, :]
        memory["sin"], memory["cos"] = np.abs(np.sin(d)), np.cos(d)
    lateral, along = r * memory["sin"], r * memory["cos"]
    reach = along - np.sqrt(np.maximum(HALF_WIDTH**2 - lateral**2, 0.0))
    free = np.where((lateral <= HALF_WIDTH) & (along > 0.1), reach, np.inf).min(axis=1)
    free = np.minimum(free, np.minimum(r, goal_distance))
    # Of the directions open for a metre (or to the goal), the one nearest the
    # goal's; with none open, the one with the most room.
    open_ = free >= min(1.0, goal_distance)
    if open_.any():
        cost = np.abs(angles - goal_bearing) + np.abs(angles - last)
        best = int(np.argmin(np.where(open_, cost, np.inf)))
    else:
        best = int(np.argmax(free))
    heading = float(angles[best])
    memory["heading"] = theta + heading
    # As fast as the chosen direction is open, and slower the nearer anything is
    # (a turn sweeps the body's corners through what is beside it).
    room = min(float(free[best]), SLOWING * (float(r.min()) - STOP_RANGE))
    linear = float(np.clip(0.8 * room, 0.0, 1.2)) * max(0.0, math.cos(heading))
    return linear, 1.5 * heading


def drive(ep: pathlab.Episode) -> pathlab.v1.pathlab_pb2.Run:
    scan, memory, best = None, {}, (math.inf, 0.0)
    while not ep.over:
        # Giving up after 15 s without coming 0.25 m closer to the goal.
        distance, t = math.hypot(*ep.goal()), ep.observation.t
        if distance < best[0] - 0.25:
            best = (distance, t)
        elif t - best[1] > 15.0:
            ep.give_up("stuck", "no progress for 15 s")
            break
        scan = ep.scan() or scan
        if scan is None:
            ep.drive(0.0, 0.0)
            continue
        # Every fourth beam is enough to steer by.
        ep.drive(*gap_follow(ep, pathlab.ranges(scan)[::4], pathlab.beam_angles(scan)[::4], memory))
    assert ep.record is not None
    return ep.record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("barn_dir")
    parser.add_argument("--runs", type=int, default=10)
    args = parser.parse_args()
    client = pathlab.Client()
    numbers = pathlab.gym.barn_worlds(args.barn_dir)
    for n in numbers:
        client.upload_barn_world(args.barn_dir, n)
    exp = client.submit([f"world_{n}" for n in numbers], ["dwa", "psofs-fast"], external=["gap"],
                        runs=args.runs, robot="jackal", params=pathlab.BARN_RULES)
    print(f"experiment {exp.id}: {len(numbers)} worlds, {args.runs} runs each")

    def run(slot: tuple[str, int]) -> pathlab.v1.pathlab_pb2.Run:
        with client.episode(slot[0], "gap", experiment_id=exp.id, run_index=slot[1]) as ep:
            return drive(ep)

    slots = [(w, i) for w in exp.worlds for i in range(args.runs)]
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(run, slots))
    client.wait(exp.id)
    for s in client.barn(exp.id).summary:
        print(f"{s.planner:>10}: success {s.success:.3f}, BARN score {s.mean_score:.4f}")
    for line in client.ttests(exp.id, reference="dwa").summary.text:
        print(line)
    print("dashboard:", client.dashboard(exp.id))


if __name__ == "__main__":
    main()
