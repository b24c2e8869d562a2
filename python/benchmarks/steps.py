#!/usr/bin/env python3
"""Environment steps a second through the simulation stream, on loopback:
one `pathlab/Barn-v0` (or Room-v0) alone, then 8 in one vector env (one
`make_vec`: the lanes of one `Episodes` stream), each env's rate beside the
one alone. Then the same robot, rules and worlds with no Gymnasium: one
`pathlab.Episode`, and each of 8 lanes of one `Episodes` stream: what the
simulator and the stream cost without the env's own work. Medians of 3 rounds.

    python3 python/benchmarks/steps.py [BARN_DIR] [--steps 4000]

Without BARN_DIR, pathlab/Room-v0. The server is PATHLAB_GRPC's, or one this
starts (a release build is what the book's figures use: PATHLAB_BIN).
"""

import argparse
import statistics
import time

import gymnasium
import numpy as np

import pathlab
from pathlab.episode import BARN_RULES


def rate(env, steps: int, n: int) -> float:
    """Steps a second of each of the `n` envs (resets included)."""
    env.reset(seed=1)
    action = np.tile(np.array([0.5, 0.2], np.float32), (n, 1)) if n > 1 else np.array([0.5, 0.2], np.float32)
    started = time.perf_counter()
    for _ in range(steps // n if n > 1 else steps):
        out = env.step(action)
        if n == 1 and (out[2] or out[3]):
            env.reset()
    return (steps // n if n > 1 else steps) / (time.perf_counter() - started)


def raw_rate(client: pathlab.Client, worlds: list[str], kwargs: dict, steps: int, n: int) -> float:
    """Steps a second of each of `n` episodes driven at a constant command
    with no Gymnasium (n = 1: a `pathlab.Episode`; else lanes of one stream),
    each reopened at its end with the next seed, in the next of `worlds`."""
    seed = 0
    if n == 1:
        done, started = 0, time.perf_counter()
        while done < steps:
            seed += 1
            with client.episode(worlds[seed % len(worlds)], "steps", seed=seed, **kwargs) as ep:
                while not ep.over and done < steps:
                    ep.drive(0.5, 0.2)
                    done += 1
        return steps / (time.perf_counter() - started)
    with client.episodes() as batch:
        lanes = [batch.lane(i) for i in range(n)]
        started = time.perf_counter()
        for _ in range(steps // n):
            for lane in lanes:
                if lane.over:
                    seed += 1
                    lane.open(worlds[seed % len(worlds)], "steps", seed=seed, **kwargs)
                else:
                    lane.drive(0.5, 0.2)
            batch.flush()
        return (steps // n) / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("barn_dir", nargs="?")
    parser.add_argument("--steps", type=int, default=4000)
    args = parser.parse_args()
    client = pathlab.Client()
    env_id, kwargs = ("pathlab/Barn-v0", {"barn_dir": args.barn_dir}) if args.barn_dir else ("pathlab/Room-v0", {})
    one = gymnasium.make(env_id, client=client, **kwargs)
    many = gymnasium.make_vec(env_id, num_envs=8, vectorization_mode="vector_entry_point", client=client, **kwargs)
    alone = statistics.median(rate(one, args.steps, 1) for _ in range(3))
    each = statistics.median(rate(many, args.steps * 2, 8) for _ in range(3))
    worlds = one.unwrapped.worlds
    if args.barn_dir:
        for world in worlds:
            client.upload_barn_world(args.barn_dir, int(world.split("_")[1]))
        raw_kwargs: dict = {"robot": "jackal", "params": BARN_RULES}
    else:
        raw_kwargs = {"robot": "burger"}
    raw_one = statistics.median(raw_rate(client, worlds, raw_kwargs, args.steps, 1) for _ in range(3))
    raw_each = statistics.median(raw_rate(client, worlds, raw_kwargs, args.steps * 2, 8) for _ in range(3))
    print(f"| {env_id} | one env | {alone:.0f} steps/s |")
    print(f"| {env_id} | each of 8 in one vector env | {each:.0f} steps/s ({8 * each:.0f} together) | {alone / each:.2f}x slower |")
    print(f"| {env_id}, no gym | one episode | {raw_one:.0f} steps/s |")
    print(f"| {env_id}, no gym | each of 8 lanes of one stream | {raw_each:.0f} steps/s ({8 * raw_each:.0f} together) | {alone / raw_each:.2f}x slower than one env |")


if __name__ == "__main__":
    main()
