"""Gymnasium environments over pathlab's simulator (the `Simulate` stream).

    import gymnasium, pathlab.gym
    env = gymnasium.make("pathlab/Barn-v0", barn_dir="path/to/barn")   # BARN's worlds, the Jackal, BARN's rules
    env = gymnasium.make("pathlab/Room-v0")                            # the paper's worlds, the Burger
    envs = gymnasium.make_vec("pathlab/Barn-v0", num_envs=8, vectorization_mode="vector_entry_point",
                              barn_dir="path/to/barn")                  # 8 in lanes of one stream

Each reset opens an episode in a world drawn from the environment's worlds
(`options={"world": name}` picks one) with a seed drawn from the
environment's generator, so `reset(seed=s)` replays the same run.

Observation (a `Dict`):
  * `scan`: the newest LiDAR scan's ranges (m), beam by beam from the
    sensor's first angle, each beam without a return at `range_max`
    (before the first scan arrives, all `range_max`);
  * `goal`: the goal in the robot's frame, (ahead, left) in metres, from
    odometry's pose;
  * `velocity`: odometry's (linear m/s, angular rad/s).
Action: a `Box` (linear m/s, angular rad/s) within the robot's top speed and
turn rate; the service also holds each command within a control period's
acceleration, as it does pathlab's own planners'.
Reward: the metres of progress toward the goal this step (by odometry), plus
+10 on arrival and -10 on a collision or on stopping where the goal is not.
`terminated` on arrival, collision or a miss; `truncated` on the time limit
(BARN's 100 s) or when the robot has made no progress for `sim.stuck_time`.
The last step's `info` has `outcome` and `record` (the run's
`pathlab.v1.Run`).
"""

from __future__ import annotations

import math
import os
import re
from typing import Any, Sequence

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space

from .client import Client
from .episode import BARN_RULES, Episode, Episodes, Lane, ranges
from .v1 import pathlab_pb2 as pb

ARRIVAL_REWARD = 10.0
CRASH_REWARD = -10.0

_TERMINAL = {pb.OUTCOME_REACHED, pb.OUTCOME_COLLISION, pb.OUTCOME_MISSED, pb.OUTCOME_NO_PATH}


def barn_worlds(barn_dir: str) -> list[int]:
    """The world numbers of a BARN directory (worlds/world_N.world with path_files/path_N.npy)."""
    found = []
    for name in os.listdir(os.path.join(barn_dir, "worlds")):
        m = re.fullmatch(r"world_(\d+)\.world", name)
        if m and os.path.exists(os.path.join(barn_dir, "path_files", f"path_{m.group(1)}.npy")):
            found.append(int(m.group(1)))
    if not found:
        raise ValueError(f"{barn_dir} has no worlds/world_N.world with path_files/path_N.npy")
    return sorted(found)


class _Runner:
    """One environment's episodes: opening them, and their observations and rewards."""

    def __init__(self, client: Client, worlds: Sequence[str], robot: str | None, params: dict | None,
                 planner: str, prepare: Any = None, like: _Runner | None = None,
                 lane: Lane | None = None) -> None:
        self.client, self.worlds, self.robot, self.params = client, list(worlds), robot, params
        self.planner, self.prepare, self.lane = planner, prepare, lane
        self.episode: Episode | Lane | None = None
        if like is not None:  # Another env of the same kind: its spaces, no probe.
            self.beams, self.range_max = like.beams, like.range_max
            self.max_speed, self.max_turn_rate = like.max_speed, like.max_turn_rate
            self.observation_space, self.action_space = like.observation_space, like.action_space
            return
        # The spaces, from a first episode's parameters and first scan.
        probe = self.open(self.worlds[0], seed=0, alone=True)
        assert isinstance(probe, Episode)
        sim = probe.params.sim
        while probe.scan() is None and probe.drive(0.0, 0.0) is not None:
            pass
        scan = probe.scan()
        if scan is None:
            raise RuntimeError(f"no scan arrived in {self.worlds[0]} before the run ended")
        self.beams = len(scan.ranges)
        self.range_max = float(scan.range_max)
        probe.close()
        self.max_speed, self.max_turn_rate = float(sim.max_speed), float(sim.max_turn_rate)
        f32 = np.float32
        self.observation_space = spaces.Dict({
            "scan": spaces.Box(0.0, self.range_max, (self.beams,), f32),
            "goal": spaces.Box(-np.inf, np.inf, (2,), f32),
            "velocity": spaces.Box(-np.inf, np.inf, (2,), f32),
        })
        self.action_space = spaces.Box(
            np.array([-self.max_speed, -self.max_turn_rate], f32),
            np.array([self.max_speed, self.max_turn_rate], f32),
            dtype=f32,
        )

    def open(self, world: str, seed: int, alone: bool = False) -> Episode | Lane:
        """The episode in `world` with `seed`: in the runner's lane (queued:
        the next flush opens it), or else on a stream of its own."""
        if self.prepare is not None:
            self.prepare(world)
        kwargs = {"robot": self.robot, "params": self.params, "seed": seed}
        if self.lane is not None and not alone:
            self.lane.open(world, self.planner, **kwargs)
            return self.lane
        return self.client.episode(world, self.planner, **kwargs)

    def reset(self, rng: np.random.Generator, options: dict | None) -> tuple[dict, dict]:
        self.begin(rng, options)
        return self.started()

    def begin(self, rng: np.random.Generator, options: dict | None) -> None:
        """Opens the next episode (in a lane: queues its open)."""
        self.close()
        world = (options or {}).get("world") or self.worlds[int(rng.integers(len(self.worlds)))]
        seed = int(rng.integers(2**63))
        self.episode = self.open(world, seed)
        self.info = {"world": world, "seed": seed}

    def started(self) -> tuple[dict, dict]:
        """The first observation of the episode `begin` opened."""
        assert self.episode is not None
        if isinstance(self.episode, Lane):
            self.episode.receive()
        self.scan = np.full(self.beams, self.range_max, np.float32)
        obs = self.observe()
        self.distance = math.hypot(*self.goal_xy) if not self.episode.over else 0.0
        return obs, self.info

    def observe(self) -> dict:
        ep = self.episode
        assert ep is not None
        if not ep.over:
            scan = ep.scan()
            if scan is not None:
                self.scan = ranges(scan)[: self.beams]
            self.goal_xy = ep.goal()
            self.goal = np.array(self.goal_xy, np.float32)
            self.velocity = np.array(ep.velocity(), np.float32)
        return {"scan": self.scan.copy(), "goal": self.goal.copy(), "velocity": self.velocity.copy()}

    def post(self, action: np.ndarray) -> None:
        assert self.episode is not None, "reset first"
        linear = min(max(float(action[0]), -self.max_speed), self.max_speed)
        angular = min(max(float(action[1]), -self.max_turn_rate), self.max_turn_rate)
        if isinstance(self.episode, Lane):
            self.episode.drive(linear, angular)
        else:
            self.episode.post(pb.DriveCommand(
                velocity=pb.Twist2D(linear=linear, angular=angular), state=pb.DRIVE_STATE_DRIVING,
            ))

    def receive(self) -> tuple[dict, float, bool, bool, dict]:
        ep = self.episode
        assert ep is not None
        ep.receive()
        obs = self.observe()
        if not ep.over:
            d = math.hypot(*self.goal_xy)
            reward, self.distance = self.distance - d, d
            return obs, float(reward), False, False, {}
        record = ep.record
        assert record is not None
        outcome = record.outcome
        reward = {pb.OUTCOME_REACHED: ARRIVAL_REWARD, pb.OUTCOME_COLLISION: CRASH_REWARD,
                  pb.OUTCOME_MISSED: CRASH_REWARD}.get(outcome, 0.0)
        terminated = outcome in _TERMINAL
        info = {"outcome": pb.Outcome.Name(outcome), "record": record}
        return obs, float(reward), terminated, not terminated, info

    def close(self) -> None:
        if self.episode is not None:
            self.episode.close()
            self.episode = None


class PathlabEnv(gymnasium.Env):
    """One robot in pathlab's simulator, episode after episode."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, worlds: Sequence[str], *, robot: str | None = None, params: dict | None = None,
                 planner: str = "gym", client: Client | None = None, prepare: Any = None) -> None:
        self._own_client = client is None
        self.client = client or Client()
        self._runner = _Runner(self.client, worlds, robot, params, planner, prepare)
        self.worlds: list[str] = list(worlds)
        """The worlds a reset draws from."""
        self.observation_space = self._runner.observation_space
        self.action_space = self._runner.action_space

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        super().reset(seed=seed)
        return self._runner.reset(self.np_random, options)

    def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict]:
        self._runner.post(action)
        return self._runner.receive()

    def close(self) -> None:
        self._runner.close()
        if self._own_client:
            self.client.close()


class _Barn:
    """BARN's worlds from a directory, uploaded as an episode first needs each."""

    def __init__(self, client: Client, barn_dir: str | None, worlds: Sequence[int] | None) -> None:
        barn_dir = barn_dir or os.environ.get("PATHLAB_BARN_DIR")
        if not barn_dir:
            raise ValueError(
                "pathlab/Barn-v0 needs BARN's worlds: barn_dir=DIR (or PATHLAB_BARN_DIR), a directory "
                "with worlds/world_N.world and path_files/path_N.npy"
            )
        self.client, self.dir = client, barn_dir
        self.numbers = list(worlds) if worlds is not None else barn_worlds(barn_dir)
        self.names = [f"world_{n}" for n in self.numbers]
        self.uploaded: set[str] = set()

    def prepare(self, name: str) -> None:
        if name not in self.uploaded:
            self.client.upload_barn_world(self.dir, int(name.split("_")[1]))
            self.uploaded.add(name)


class BarnEnv(PathlabEnv):
    """`pathlab/Barn-v0`: BARN's worlds (from `barn_dir`; `worlds` to choose some by
    number), BARN's Jackal and rules (1 m, 100 s)."""

    def __init__(self, barn_dir: str | None = None, worlds: Sequence[int] | None = None, *,
                 robot: str = "jackal", planner: str = "gym", client: Client | None = None) -> None:
        own = client is None
        client = client or Client()
        barn = _Barn(client, barn_dir, worlds)
        super().__init__(barn.names, robot=robot, params=BARN_RULES, planner=planner, client=client,
                         prepare=barn.prepare)
        self._own_client = own


class RoomEnv(PathlabEnv):
    """`pathlab/Room-v0`: the paper's built-in worlds (easy, medium, hard), the
    TurtleBot3 Burger and the paper's rules."""

    def __init__(self, worlds: Sequence[str] = ("easy", "medium", "hard"), *, planner: str = "gym",
                 client: Client | None = None) -> None:
        super().__init__(worlds, robot="burger", planner=planner, client=client)


class PathlabVectorEnv(VectorEnv):
    """`num_envs` environments whose episodes share one stream
    (`pathlab.Episodes`, a lane each): each step sends every command in one
    message and reads every answer in one, and the service steps the lanes at
    once. Resets as Gymnasium's next-step autoreset does."""

    def __init__(self, num_envs: int, worlds: Sequence[str], *, robot: str | None = None,
                 params: dict | None = None, planner: str = "gym", client: Client | None = None,
                 prepare: Any = None) -> None:
        self._own_client = client is None
        self.client = client or Client()
        self.batch: Episodes = self.client.episodes()
        first = _Runner(self.client, worlds, robot, params, planner, prepare, lane=self.batch.lane(0))
        self.runners = [first] + [
            _Runner(self.client, worlds, robot, params, planner, prepare, like=first, lane=self.batch.lane(i))
            for i in range(1, num_envs)
        ]
        self.num_envs = num_envs
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}
        self._done = np.zeros(num_envs, bool)
        self._rngs: list[np.random.Generator] = []

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None) -> tuple[dict, dict]:
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
        self._rngs = [np.random.default_rng(s) for s in seeds]
        for i, r in enumerate(self.runners):
            r.begin(self._rngs[i], options)
        self.batch.flush()
        observations, infos = [], {}
        for i, r in enumerate(self.runners):
            obs, info = r.started()
            observations.append(obs)
            infos = self._add_info(infos, info, i)
        self._done[:] = False
        return self._batch(observations), infos

    def step(self, actions: np.ndarray) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        for i, r in enumerate(self.runners):
            if self._done[i]:
                r.begin(self._rngs[i], None)
            else:
                r.post(actions[i])
        self.batch.flush()
        observations = []
        rewards = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, bool)
        truncated = np.zeros(self.num_envs, bool)
        infos: dict = {}
        for i, r in enumerate(self.runners):
            if self._done[i]:
                obs, info = r.started()
            else:
                obs, rewards[i], terminated[i], truncated[i], info = r.receive()
            observations.append(obs)
            infos = self._add_info(infos, info, i)
        self._done = terminated | truncated
        return self._batch(observations), rewards, terminated, truncated, infos

    def _batch(self, observations: list[dict]) -> dict:
        return {key: np.stack([o[key] for o in observations]) for key in ("scan", "goal", "velocity")}

    def close_extras(self, **kwargs: Any) -> None:
        for r in self.runners:
            r.close()
        self.batch.close()
        if self._own_client:
            self.client.close()


class BarnVectorEnv(PathlabVectorEnv):
    """`pathlab/Barn-v0` vectorised over one channel."""

    def __init__(self, num_envs: int, barn_dir: str | None = None, worlds: Sequence[int] | None = None, *,
                 robot: str = "jackal", planner: str = "gym", client: Client | None = None) -> None:
        own = client is None
        client = client or Client()
        barn = _Barn(client, barn_dir, worlds)
        super().__init__(num_envs, barn.names, robot=robot, params=BARN_RULES, planner=planner,
                         client=client, prepare=barn.prepare)
        self._own_client = own


class RoomVectorEnv(PathlabVectorEnv):
    """`pathlab/Room-v0` vectorised over one channel."""

    def __init__(self, num_envs: int, worlds: Sequence[str] = ("easy", "medium", "hard"), *,
                 planner: str = "gym", client: Client | None = None) -> None:
        super().__init__(num_envs, worlds, robot="burger", planner=planner, client=client)


def register() -> None:
    """Registers pathlab/Barn-v0 and pathlab/Room-v0 (importing pathlab does)."""
    for name, env, vec in (("Barn", "BarnEnv", "BarnVectorEnv"), ("Room", "RoomEnv", "RoomVectorEnv")):
        env_id = f"pathlab/{name}-v0"
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=f"pathlab.gym:{env}",
                               vector_entry_point=f"pathlab.gym:{vec}", disable_env_checker=False)


register()
