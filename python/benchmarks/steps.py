#!/usr/bin/env python3
"""Environment steps a second through the simulation stream, on loopback:
one `pathlab/Barn-v0` (or Room-v0) alone, then 8 in one vector env (one
`make_vec`: the lanes of one `Episodes` stream), each env's rate beside the
one alone. Medians of 3 rounds.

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
    print(f"| {env_id} | one env | {alone:.0f} steps/s |")
    print(f"| {env_id} | each of 8 in one vector env | {each:.0f} steps/s ({8 * each:.0f} together) | {alone / each:.2f}x slower |")


if __name__ == "__main__":
    main()
