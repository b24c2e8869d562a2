"""`pathlab.Client`: pathlab's REST and gRPC APIs from Python.

    client = pathlab.Client()            # PATHLAB_GRPC / PATHLAB_URL / PATHLAB_TOKEN, or its own server
    exp = client.submit(worlds=["easy"], planners=["astar", "psofs"], runs=10)
    exp = client.wait(exp.id)            # follows Watch to the end
    fronts = client.pareto(exp.id)       # pathlab.v1.ParetoResponse
    tests = client.ttests(exp.id, reference="psofs")

gRPC answers are the generated messages (`pathlab.v1.pathlab_pb2`, typed by
their `.pyi`); an experiment's state is an `Experiment` dataclass; REST-only
resources (`runs.csv`, the dashboard) and any JSON resource come through
`get_json` / `get_text`.
"""

from __future__ import annotations

import json
import os
import urllib.error
import urllib.request
from dataclasses import dataclass
from typing import Any, Iterator, Sequence

import grpc

from . import _service
from .episode import Episode, Episodes, params_message, robot_code
from .v1 import pathlab_pb2 as pb
from .v1 import pathlab_pb2_grpc as pb_grpc

_STATUS = {
    pb.EXPERIMENT_STATUS_QUEUED: "queued",
    pb.EXPERIMENT_STATUS_RUNNING: "running",
    pb.EXPERIMENT_STATUS_DONE: "done",
    pb.EXPERIMENT_STATUS_FAILED: "failed",
    pb.EXPERIMENT_STATUS_CANCELLED: "cancelled",
}
_OVER = ("done", "failed", "cancelled")


class ApiError(RuntimeError):
    """The service refused a request: its gRPC code or HTTP status, and why."""

    def __init__(self, code: str, message: str) -> None:
        self.code = code
        self.message = message
        super().__init__(f"{code}: {message}")


@dataclass(frozen=True)
class Progress:
    """An experiment's runs: planned, done, failed."""

    planned: int
    done: int
    failed: int


@dataclass(frozen=True)
class Experiment:
    """An experiment as the service has it now."""

    id: str
    status: str
    """queued, running, done, failed or cancelled."""
    progress: Progress
    worlds: list[str]
    planners: list[str]
    external: list[str]
    """The planners whose runs episodes fill (pathlab.Episode with experiment_id)."""
    runs: int
    seed: int

    @property
    def over(self) -> bool:
        return self.status in _OVER


def _experiment(m: pb.Experiment) -> Experiment:
    return Experiment(
        id=m.id,
        status=_STATUS.get(m.status, "unspecified"),
        progress=Progress(m.progress.planned, m.progress.done, m.progress.failed),
        worlds=list(m.worlds),
        planners=list(m.planners),
        external=list(m.spec.external),
        runs=m.runs,
        seed=m.seed,
    )


def _metrics(name: str) -> int:
    return {"paper": pb.METRIC_SET_PAPER, "exact": pb.METRIC_SET_EXACT}[name]


class Client:
    """A pathlab service's APIs over one gRPC channel (and REST where only REST serves)."""

    def __init__(self, grpc_address: str | None = None, url: str | None = None, token: str | None = None) -> None:
        self.address = _service.locate(grpc_address, url, token)
        self.channel = grpc.insecure_channel(
            self.address.grpc,
            options=[("grpc.max_receive_message_length", 64 * 1024 * 1024)],
        )
        self._metadata = (("authorization", f"Bearer {self.address.token}"),) if self.address.token else None
        self.worlds = pb_grpc.WorldsStub(self.channel)
        """The Worlds service's stub, for what this class does not wrap."""
        self.experiments = pb_grpc.ExperimentsStub(self.channel)
        """The Experiments service's stub."""

    def close(self) -> None:
        self.channel.close()

    def __deepcopy__(self, memo: dict) -> Client:
        # A handle to the service: environments copied from one spec (as
        # Gymnasium's checker makes them) share it.
        return self

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _call(self, method: Any, request: Any) -> Any:
        try:
            return method(request, metadata=self._metadata)
        except grpc.RpcError as e:
            raise ApiError(e.code().name, e.details() or "") from None  # type: ignore[attr-defined]

    # Worlds

    def upload_barn_world(self, directory: str, n: int) -> pb.WorldEntry:
        """BARN's world `n` from `directory` (its worlds/world_N.world and
        path_files/path_N.npy, as `pathlab benchmark barn` reads them), stored as
        `world_N` with its reference path; storing it again is a no-op."""
        with open(os.path.join(directory, "worlds", f"world_{n}.world"), encoding="utf-8") as f:
            sdf = f.read()
        with open(os.path.join(directory, "path_files", f"path_{n}.npy"), "rb") as f:
            npy = f.read()
        return self._call(
            self.worlds.CreateWorld,
            pb.CreateWorldRequest(sdf=sdf, name=f"world_{n}", preset="barn", reference_npy=npy),
        )

    # Experiments

    def submit(
        self,
        worlds: Sequence[str],
        planners: Sequence[str] = (),
        *,
        external: Sequence[str] = (),
        runs: int = 10,
        seed: int = 1,
        seeds: Sequence[int] = (),
        robot: str | None = None,
        params: dict | None = None,
        priority: int = 0,
    ) -> Experiment:
        """Submits an experiment: pathlab's `planners` run by its workers, the
        `external` planners' runs left for episodes to fill."""
        m = self._call(
            self.experiments.Submit,
            pb.SubmitRequest(
                worlds=list(worlds), planners=list(planners), external=list(external),
                runs=runs, seed=seed, seeds=list(seeds), robot=robot_code(robot),
                params=params_message(params), priority=priority,
            ),
        )
        return _experiment(m)

    def get(self, id: str) -> Experiment:
        return _experiment(self._call(self.experiments.Get, pb.GetExperimentRequest(id=id)))

    def watch(self, id: str) -> Iterator[Progress]:
        """The experiment's progress now, then at each run's end, until it is over."""
        try:
            for p in self.experiments.Watch(pb.GetExperimentRequest(id=id), metadata=self._metadata):
                yield Progress(p.progress.planned, p.progress.done, p.progress.failed)
        except grpc.RpcError as e:
            raise ApiError(e.code().name, e.details() or "") from None  # type: ignore[attr-defined]

    def wait(self, id: str) -> Experiment:
        """Follows the experiment until it is over (an experiment with external
        planners is over once episodes have filled their runs)."""
        for _ in self.watch(id):
            pass
        return self.get(id)

    def cancel(self, id: str) -> Experiment:
        return _experiment(self._call(self.experiments.Cancel, pb.GetExperimentRequest(id=id)))

    def runs(self, id: str, *, world: str = "", planner: str = "", trajectory: bool = False) -> list[pb.Run]:
        """Every stored run of the experiment (the listing's pages, followed)."""
        out: list[pb.Run] = []
        cursor = ""
        while True:
            page = self._call(
                self.experiments.ListRuns,
                pb.ListRunsRequest(id=id, world=world, planner=planner, limit=500, cursor=cursor,
                                   include_trajectory=trajectory),
            )
            out.extend(page.runs)
            cursor = page.next
            if not cursor:
                return out

    def pareto(self, id: str, metrics: str = "paper") -> pb.ParetoResponse:
        return self._call(self.experiments.GetParetoFront, pb.ParetoRequest(id=id, metrics=_metrics(metrics)))

    def ttests(self, id: str, reference: str = "", metrics: str = "paper") -> pb.TTestsResponse:
        """Student, Welch and paired t-tests of each planner against `reference`."""
        return self._call(
            self.experiments.GetTTests, pb.TTestsRequest(id=id, reference=reference, metrics=_metrics(metrics))
        )

    def stats(self, id: str, reference: str = "", metrics: str = "paper") -> pb.StatsResponse:
        """Rank tests, effect sizes and intervals beside the t-tests."""
        return self._call(
            self.experiments.GetStats, pb.TTestsRequest(id=id, reference=reference, metrics=_metrics(metrics))
        )

    def barn(self, id: str) -> pb.BarnReport:
        """BARN's report: per-run scores and each planner's success and mean score."""
        return self._call(self.experiments.GetBarn, pb.GetExperimentRequest(id=id))

    # The simulation stream

    def episode(self, world: str, planner: str, **kwargs: Any) -> Episode:
        """Opens an episode (see `pathlab.Episode` for the arguments)."""
        return Episode(self.channel, world, planner, token=self.address.token, **kwargs)

    def episodes(self) -> Episodes:
        """A stream of many episodes in lanes, stepped together (see `pathlab.Episodes`)."""
        return Episodes(self.channel, token=self.address.token)

    # REST

    def url(self, path: str) -> str:
        if self.address.url is None:
            raise ApiError("NO_URL", "the REST base URL is unknown: set PATHLAB_URL")
        return self.address.url + path

    def get_text(self, path: str) -> str:
        """GET a REST resource as text (e.g. `/v1/experiments/ID/runs.csv`)."""
        request = urllib.request.Request(self.url(path))
        try:
            with urllib.request.urlopen(request, timeout=120) as r:
                return r.read().decode("utf-8")
        except urllib.error.HTTPError as e:
            raise ApiError(str(e.code), e.read().decode("utf-8", "replace")) from None

    def get_json(self, path: str) -> Any:
        """GET a REST resource's JSON (e.g. `/v1/experiments/ID/barn`)."""
        return json.loads(self.get_text(path))

    def post_json(self, path: str, body: Any) -> Any:
        """POST JSON to a REST resource (with the token); the answer's JSON."""
        headers = {"content-type": "application/json"}
        if self.address.token:
            headers["authorization"] = f"Bearer {self.address.token}"
        request = urllib.request.Request(self.url(path), data=json.dumps(body).encode(), headers=headers)
        try:
            with urllib.request.urlopen(request, timeout=120) as r:
                return json.loads(r.read())
        except urllib.error.HTTPError as e:
            raise ApiError(str(e.code), e.read().decode("utf-8", "replace")) from None

    def runs_csv(self, id: str) -> str:
        return self.get_text(f"/v1/experiments/{id}/runs.csv")

    def dashboard(self, id: str) -> str:
        """The URL of the experiment's page on the dashboard."""
        return self.url(f"/experiments/{id}")


def _point(p: Sequence[float]) -> pb.Point:
    return pb.Point(x=float(p[0]), y=float(p[1]))
