"""pathlab/Barn-v0 and pathlab/Room-v0: Gymnasium's checker, replays by seed,
the vector environment over one channel, and an environment that starts its
own service."""

from __future__ import annotations

import os
import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pathlab
import pathlab.gym


def test_room_passes_gymnasiums_checker(client: pathlab.Client) -> None:
    env = gymnasium.make("pathlab/Room-v0", client=client)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space["scan"].shape == (360,)
    assert env.action_space.high.tolist() == pytest.approx([0.22, 2.84])
    env.close()


def test_barn_passes_gymnasiums_checker(client: pathlab.Client, calibration: str) -> None:
    env = gymnasium.make("pathlab/Barn-v0", barn_dir=calibration, client=client)
    check_env(env.unwrapped, skip_render_check=True)
    # BARN's UST-10: 720 beams over 270 degrees.
    assert env.observation_space["scan"].shape == (720,)
    assert env.unwrapped.worlds == [f"world_{n}" for n in pathlab.gym.barn_worlds(calibration)]
    env.close()


def rollout(env: gymnasium.Env, seed: int, steps: int) -> tuple[list, dict]:
    obs, info = env.reset(seed=seed)
    trace = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, last = env.step(np.array([0.5, 0.3], np.float32))
        trace.append((obs, reward))
        if terminated or truncated:
            return trace, last
    return trace, info


def test_an_episode_replays_by_seed_and_ends_as_documented(client: pathlab.Client, calibration: str) -> None:
    env = gymnasium.make("pathlab/Barn-v0", barn_dir=calibration, worlds=[0, 36], client=client)
    a, end = rollout(env, 7, 3000)
    b, _ = rollout(env, 7, 3000)
    assert len(a) == len(b)
    for x, y in zip(a[1:], b[1:]):
        assert x[1] == y[1] and all(np.array_equal(x[0][k], y[0][k]) for k in x[0])
    assert end["outcome"] in ("OUTCOME_COLLISION", "OUTCOME_TIMEOUT", "OUTCOME_STUCK", "OUTCOME_REACHED")
    assert end["record"].planner == "gym"
    # Driving into an obstacle: terminated with the crash's reward.
    if end["outcome"] == "OUTCOME_COLLISION":
        assert a[-1][1] == pathlab.gym.CRASH_REWARD
    env.close()


def test_the_vector_env_steps_its_episodes_over_one_channel(client: pathlab.Client) -> None:
    envs = gymnasium.make_vec("pathlab/Room-v0", num_envs=4, vectorization_mode="vector_entry_point", client=client)
    obs, infos = envs.reset(seed=3)
    assert obs["scan"].shape == (4, 360) and len(set(infos["seed"])) == 4
    ends = 0
    for _ in range(400):
        obs, rewards, terminated, truncated, infos = envs.step(np.tile([0.22, 0.0], (4, 1)).astype(np.float32))
        ends += int((terminated | truncated).sum())
        assert envs.observation_space.contains(obs)
    assert ends >= 4, "each robot drove into a wall at least once and was reset"
    envs.close()


def test_each_of_the_vector_envs_is_the_env_alone_with_its_seed(client: pathlab.Client) -> None:
    envs = gymnasium.make_vec("pathlab/Room-v0", num_envs=3, vectorization_mode="vector_entry_point", client=client)
    env = gymnasium.make("pathlab/Room-v0", client=client)
    action = np.array([0.2, 0.4], np.float32)
    many, _ = envs.reset(seed=11)
    together = [many] + [envs.step(np.tile(action, (3, 1)))[0] for _ in range(60)]
    for i in range(3):
        obs, _ = env.reset(seed=11 + i)
        trace = [obs]
        for _ in range(60):
            obs, reward, terminated, truncated, _ = env.step(action)
            trace.append(obs)
            if terminated or truncated:
                break
        assert len(trace) > 10
        for k in ("scan", "goal", "velocity"):
            assert all(np.array_equal(a[k], b[k][i]) for a, b in zip(trace, together)), (i, k)
    envs.close()
    env.close()


def test_an_env_with_no_service_starts_its_own(calibration: str) -> None:
    env = dict(os.environ, PATHLAB_BIN=pathlab._service.binary(), PATHLAB_BARN_DIR=calibration)
    for name in ("PATHLAB_GRPC", "PATHLAB_URL", "PATHLAB_TOKEN"):
        env.pop(name, None)
    probe = (
        "import gymnasium, pathlab; e = gymnasium.make('pathlab/Barn-v0'); o, _ = e.reset(seed=1); "
        "print(o['scan'].shape[0], e.unwrapped.client.address.grpc); e.close()"
    )
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[0] == "720"
