"""`pathlab.Episode`: one run of pathlab's simulator, driven by your planner over
the `pathlab.v1.Simulate` stream (docs/simulate-stream.md).

    with client.episode("world_36", planner="mine", robot="jackal", rules="barn") as ep:
        obs = ep.observation
        while obs is not None:
            obs = ep.drive(0.5, 0.0)
        print(ep.record.outcome)

Each call sends one command and returns the next observation, one control
period later (`ep.params.sim.dt`), or `None` once the run is over; the run's
record is then `ep.record` (a `pathlab.v1.Run`, the one pathlab's own
planners' runs have). Velocities are held within the robot's limits, as
pathlab's planners' are.
"""

from __future__ import annotations

import math
import queue
from typing import Iterator

import grpc
import numpy as np

from .v1 import pathlab_pb2 as pb
from .v1 import pathlab_pb2_grpc as pb_grpc

_ROBOTS = {
    None: pb.ROBOT_UNSPECIFIED,
    "burger": pb.ROBOT_BURGER,
    "jackal": pb.ROBOT_JACKAL,
    "jackal-kinematic": pb.ROBOT_JACKAL_KINEMATIC,
}

_FAILURES = {
    "no_path": pb.DRIVE_FAILURE_NO_PATH,
    "stuck": pb.DRIVE_FAILURE_STUCK,
    "timeout": pb.DRIVE_FAILURE_TIMEOUT,
}

BARN_RULES = {"sim": {"goal_tolerance": 1.0, "time_limit": 100.0}}
"""BARN's rules as parameter overrides: within 1 m of the goal, 100 s."""


class EpisodeError(RuntimeError):
    """The service ended the episode with an error (its gRPC status)."""

    def __init__(self, status: grpc.RpcError) -> None:
        self.code: grpc.StatusCode = status.code()  # type: ignore[attr-defined]
        self.details: str = status.details() or ""  # type: ignore[attr-defined]
        super().__init__(f"{self.code.name}: {self.details}")


def robot_code(robot: str | None) -> int:
    """The `Robot` enum value of a profile's name."""
    try:
        return _ROBOTS[robot]
    except KeyError:
        raise ValueError(f"robot {robot!r} is not one of burger, jackal, jackal-kinematic") from None


def params_message(overrides: dict | None) -> pb.Params | None:
    """A `Params` message of overrides as REST takes them: {"sim": {...}, "planner": {...}}."""
    if not overrides:
        return None
    unknown = set(overrides) - {"sim", "planner"}
    if unknown:
        raise ValueError(f"params has {sorted(unknown)}; only sim and planner")
    return pb.Params(
        sim=pb.SimParams(**overrides.get("sim", {})),
        planner=pb.PlannerParams(**overrides.get("planner", {})),
    )


class Episode:
    """An open episode. Close it (or use it as a context manager) to end it early."""

    def __init__(
        self,
        channel: grpc.Channel,
        world: str,
        planner: str,
        *,
        robot: str | None = None,
        params: dict | None = None,
        seed: int | None = None,
        run_index: int = 0,
        experiment_id: str | None = None,
        waypoints: bool = False,
        token: str | None = None,
    ) -> None:
        open_ = pb.SimulateOpen(
            world_id=world,
            robot=robot_code(robot),
            params=params_message(params),
            run_index=run_index,
            planner=planner,
            experiment_id=experiment_id or "",
            waypoints=waypoints,
        )
        if seed is not None:
            open_.seed = seed
        self._requests: queue.SimpleQueue[pb.SimulateRequest | None] = queue.SimpleQueue()
        self._requests.put(pb.SimulateRequest(open=open_))
        metadata = (("authorization", f"Bearer {token}"),) if token else None
        self._call = pb_grpc.SimulateStub(channel).Episode(self._outgoing(), metadata=metadata)
        self._answers: Iterator[pb.SimulateResponse] = iter(self._call)
        self._read = 0
        self.record: pb.Run | None = None
        """The run's record, once it is over."""
        self.stored_in: str | None = None
        """The experiment the run was stored in, if any."""
        first = self._next()
        if first.WhichOneof("answer") != "opened":
            raise RuntimeError(f"the episode's first answer is not opened: {first}")
        self.opened: pb.SimulateOpened = first.opened
        """What the service answered the open with: the parameters, goal, start,
        bounds, world, seed and run index of the run."""
        self.params: pb.Params = first.opened.params
        self.observation: pb.Observation | None = (
            first.opened.observation if first.opened.HasField("observation") else None
        )
        """The latest observation (`None` once the run is over)."""
        self.steps = 0
        if self.observation is None:
            self._end(self._next())

    def _outgoing(self) -> Iterator[pb.SimulateRequest]:
        while True:
            r = self._requests.get()
            if r is None:
                return
            yield r

    def _next(self) -> pb.SimulateResponse:
        try:
            r = next(self._answers)
        except grpc.RpcError as e:
            self._requests.put(None)
            raise EpisodeError(e) from None
        except StopIteration:
            raise RuntimeError("the episode's stream ended without its end") from None
        self._read = r.sequence
        return r

    def _end(self, r: pb.SimulateResponse) -> None:
        if r.WhichOneof("answer") != "end":
            raise RuntimeError(f"expected the episode's end: {r}")
        self.record = r.end.run
        self.stored_in = r.end.experiment_id or None
        self.observation = None
        self._requests.put(None)

    @property
    def over(self) -> bool:
        """Whether the run is over."""
        return self.record is not None

    def send(self, command: pb.DriveCommand) -> pb.Observation | None:
        """Sends `command`; the next observation, or `None` when the run ended."""
        self.post(command)
        return self.receive()

    def post(self, command: pb.DriveCommand) -> None:
        """Sends `command` without waiting: `receive` reads its answer (so that
        many episodes on one channel step at once)."""
        if self.over:
            raise RuntimeError("the episode is over; open a new one")
        self._requests.put(pb.SimulateRequest(command=command, answered=self._read))

    def receive(self) -> pb.Observation | None:
        """The answer to the command posted: the next observation, or `None`."""
        r = self._next()
        self.steps += 1
        if r.WhichOneof("answer") == "observation":
            self.observation = r.observation
            return self.observation
        self._end(r)
        return None

    def drive(self, linear: float, angular: float, *, new_waypoint: bool = False) -> pb.Observation | None:
        """Commands a velocity (m/s, rad/s) for the next control period."""
        return self.send(
            pb.DriveCommand(
                velocity=pb.Twist2D(linear=float(linear), angular=float(angular)),
                state=pb.DRIVE_STATE_DRIVING,
                new_waypoint=new_waypoint,
            )
        )

    def hold(self) -> pb.Observation | None:
        """No new command this period: the last one still holds."""
        return self.send(pb.DriveCommand(state=pb.DRIVE_STATE_DRIVING, hold=True))

    def arrived(self) -> pb.Observation | None:
        """The planner believes it is at the goal: the run ends."""
        return self.send(pb.DriveCommand(state=pb.DRIVE_STATE_ARRIVED))

    def give_up(self, failure: str = "no_path", reason: str = "") -> pb.Observation | None:
        """The planner gives up (`no_path`, `stuck` or `timeout`): the run ends."""
        return self.send(
            pb.DriveCommand(state=pb.DRIVE_STATE_FAILED, failure=_FAILURES[failure], reason=reason)
        )

    def close(self) -> None:
        """Ends the episode (a run not over is dropped, never stored)."""
        self._requests.put(None)
        if not self.over:
            self._call.cancel()

    def __enter__(self) -> Episode:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # What a planner usually wants of an observation.

    def pose(self) -> tuple[float, float, float]:
        """Odometry's pose (x, y, heading) of the latest observation."""
        o = self._observed()
        return o.pose.x, o.pose.y, o.pose.theta

    def velocity(self) -> tuple[float, float]:
        """Odometry's velocity (m/s, rad/s)."""
        o = self._observed()
        return o.velocity.linear, o.velocity.angular

    def goal(self) -> tuple[float, float]:
        """The goal in the robot's frame: (ahead, to the left), in metres."""
        x, y, theta = self.pose()
        dx, dy = self.opened.goal.x - x, self.opened.goal.y - y
        c, s = math.cos(theta), math.sin(theta)
        return c * dx + s * dy, -s * dx + c * dy

    def scan(self) -> pb.LaserScan | None:
        """The newest scan that arrived with the latest observation (None: none did)."""
        o = self._observed()
        return o.scans[-1] if o.scans else None

    def _observed(self) -> pb.Observation:
        if self.observation is None:
            raise RuntimeError("the episode is over: no observation")
        return self.observation


def ranges(scan: pb.LaserScan) -> np.ndarray:
    """A scan's ranges as float32, each beam with no return (inf, NaN, beyond
    range_max, below range_min) at range_max."""
    r = np.asarray(scan.ranges, dtype=np.float32)
    bad = ~np.isfinite(r) | (r > scan.range_max) | (r < scan.range_min)
    return np.where(bad, np.float32(scan.range_max), r)


def beam_angles(scan: pb.LaserScan) -> np.ndarray:
    """Each beam's angle in the robot's frame (rad), the sensor's mounting yaw included."""
    n = len(scan.ranges)
    return scan.angle_min + scan.angle_increment * np.arange(n) + scan.sensor.theta
