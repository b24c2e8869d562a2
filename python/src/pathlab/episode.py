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
from typing import Any, Iterator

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


def open_message(
    world: str,
    planner: str,
    *,
    robot: str | None = None,
    params: dict | None = None,
    seed: int | None = None,
    run_index: int = 0,
    experiment_id: str | None = None,
    waypoints: bool = False,
) -> pb.SimulateOpen:
    """The `SimulateOpen` of an episode (see `Episode` for the arguments)."""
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
    return open_


class _Observed:
    """What a planner usually wants of an episode's latest observation."""

    opened: pb.SimulateOpened
    observation: pb.Observation | None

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


class _Stream:
    """A bidirectional call fed from a queue (grpc's sync API reads the
    requests from an iterator, in a thread of its own)."""

    def __init__(self, method: Any, first: Any, token: str | None) -> None:
        self._requests: queue.SimpleQueue[Any] = queue.SimpleQueue()
        self._requests.put(first)
        metadata = (("authorization", f"Bearer {token}"),) if token else None
        self.call = method(self._outgoing(), metadata=metadata)
        self._answers: Iterator[Any] = iter(self.call)
        self.read = 0

    def _outgoing(self) -> Iterator[Any]:
        while True:
            r = self._requests.get()
            if r is None:
                return
            yield r

    def put(self, request: Any) -> None:
        self._requests.put(request)

    def next(self) -> Any:
        try:
            r = next(self._answers)
        except grpc.RpcError as e:
            self._requests.put(None)
            raise EpisodeError(e) from None
        except StopIteration:
            raise RuntimeError("the episode's stream ended without its end") from None
        self.read = r.sequence
        return r

    def close(self, cancel: bool) -> None:
        self._requests.put(None)
        if cancel:
            self.call.cancel()


class Episode(_Observed):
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
        open_ = open_message(
            world, planner, robot=robot, params=params, seed=seed, run_index=run_index,
            experiment_id=experiment_id, waypoints=waypoints,
        )
        self._stream = _Stream(pb_grpc.SimulateStub(channel).Episode, pb.SimulateRequest(open=open_), token)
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

    def _next(self) -> pb.SimulateResponse:
        r: pb.SimulateResponse = self._stream.next()
        return r

    def _end(self, r: pb.SimulateResponse) -> None:
        if r.WhichOneof("answer") != "end":
            raise RuntimeError(f"expected the episode's end: {r}")
        self.record = r.end.run
        self.stored_in = r.end.experiment_id or None
        self.observation = None
        self._stream.close(cancel=False)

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
        self._stream.put(pb.SimulateRequest(command=command, answered=self._stream.read))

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
        self._stream.close(cancel=not self.over)

    def __enter__(self) -> Episode:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


LANES = 64
"""The lanes of an `Episodes` stream: 0 to 63."""


class Episodes:
    """Many episodes in the lanes of one `Simulate.Episodes` stream, stepped
    together: every lane's request goes in one message and every answer comes
    back in one, so a step costs the round trip once, not once an episode (a
    vectorised environment's way).

        with client.episodes() as batch:
            lanes = [batch.lane(i) for i in range(8)]
            for lane in lanes:
                lane.open("world_36", "mine", robot="jackal", params=BARN_RULES)
            batch.flush()
            while not all(lane.over for lane in lanes):
                for lane in lanes:
                    if not lane.over:
                        lane.drive(*velocity_for(lane))
                batch.flush()

    A lane is an `Episode` to its planner (the same observation helpers,
    `record` at its end); `Lane.receive` flushes when its answer has not come.
    """

    def __init__(self, channel: grpc.Channel, *, token: str | None = None) -> None:
        self._stub = pb_grpc.SimulateStub(channel)
        self._token = token
        self._stream: _Stream | None = None
        self._pending: list[pb.SimulateLaneRequest] = []
        self._lanes: dict[int, Lane] = {}

    def lane(self, i: int) -> Lane:
        """Lane `i` (0 to 63)."""
        if not 0 <= i < LANES:
            raise ValueError(f"lane {i} is not one of 0 to {LANES - 1}")
        if i not in self._lanes:
            self._lanes[i] = Lane(self, i)
        return self._lanes[i]

    def _queue(self, request: pb.SimulateLaneRequest) -> None:
        self._pending.append(request)

    def flush(self) -> None:
        """Sends the lanes' requests queued in one message and hands each lane
        its answer."""
        if not self._pending:
            return
        message = pb.SimulateBatchRequest(lanes=self._pending)
        self._pending = []
        if self._stream is None:
            self._stream = _Stream(self._stub.Episodes, message, self._token)
        else:
            message.answered = self._stream.read
            self._stream.put(message)
        r: pb.SimulateBatchResponse = self._stream.next()
        for answer in r.lanes:
            self._lanes[answer.lane]._answered(answer)

    def close(self) -> None:
        """Ends the stream: every lane's run not over is dropped, never stored."""
        if self._stream is not None:
            self._stream.close(cancel=True)
            self._stream = None

    def __enter__(self) -> Episodes:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Lane(_Observed):
    """One lane of an `Episodes` stream: an episode at a time."""

    def __init__(self, batch: Episodes, index: int) -> None:
        self.batch, self.index = batch, index
        self.record: pb.Run | None = None
        """The lane's run's record, once it is over."""
        self.stored_in: str | None = None
        self.observation: pb.Observation | None = None
        self.steps = 0
        self._waiting = False
        self._opened = False

    def open(self, world: str, planner: str, **kwargs: Any) -> None:
        """Queues an episode's open in the lane (`Episode`'s arguments); a run
        the lane still has is dropped. The next flush opens it."""
        self.record, self.stored_in, self.observation, self.steps = None, None, None, 0
        self._opened = False
        self.batch._queue(pb.SimulateLaneRequest(lane=self.index, open=open_message(world, planner, **kwargs)))
        self._waiting = True

    @property
    def over(self) -> bool:
        """Whether the lane's run is over (or none was opened)."""
        if self._waiting:
            self.batch.flush()
        return self.record is not None or not self._opened

    @property
    def params(self) -> pb.Params:
        if self._waiting:
            self.batch.flush()
        return self.opened.params

    def post(self, command: pb.DriveCommand) -> None:
        """Queues `command` for the lane's run; the next flush sends it."""
        self._request().command.CopyFrom(command)

    def drive(self, linear: float, angular: float) -> None:
        """Queues a velocity (m/s, rad/s) for the next control period, as
        `Episode.drive`; the next flush sends it."""
        c = self._request().command
        c.velocity.linear, c.velocity.angular = linear, angular
        c.state = pb.DRIVE_STATE_DRIVING

    def _request(self) -> pb.SimulateLaneRequest:
        if self._waiting:
            raise RuntimeError(f"lane {self.index}'s last request has no answer yet: flush first")
        if self.record is not None or not self._opened:
            raise RuntimeError(f"lane {self.index} has no run: open one")
        r = pb.SimulateLaneRequest(lane=self.index)
        self.batch._queue(r)
        self._waiting = True
        return r

    def receive(self) -> pb.Observation | None:
        """The answer to the lane's last request (flushing, if it has not
        come): the observation, or `None` when the run is over."""
        if self._waiting:
            self.batch.flush()
        return self.observation

    def _answered(self, a: pb.SimulateLaneResponse) -> None:
        self._waiting = False
        kind = a.WhichOneof("answer")
        if kind == "opened":
            self.opened, self._opened = a.opened, True
            self.observation = a.opened.observation if a.opened.HasField("observation") else None
            if a.HasField("opened_end"):
                self._end(a.opened_end)
            return
        self.steps += 1
        if kind == "observation":
            self.observation = a.observation
        else:
            self._end(a.end)

    def _end(self, end: pb.SimulateEnd) -> None:
        self.record, self.stored_in, self.observation = end.run, end.experiment_id or None, None

    def close(self) -> None:
        """Nothing to do: a lane's run ends with its end, a new open, or the stream."""


def ranges(scan: pb.LaserScan) -> np.ndarray:
    """A scan's ranges as float32, each beam with no return (inf, NaN, beyond
    range_max, below range_min) at range_max."""
    r = np.asarray(scan.ranges, dtype=np.float32)
    # NaN fails both comparisons; inf fails the second.
    r[~((r >= scan.range_min) & (r <= scan.range_max))] = scan.range_max
    return r


def beam_angles(scan: pb.LaserScan) -> np.ndarray:
    """Each beam's angle in the robot's frame (rad), the sensor's mounting yaw included."""
    n = len(scan.ranges)
    return scan.angle_min + scan.angle_increment * np.arange(n) + scan.sensor.theta
