"""The whole REST flow through the client openapi-python-client generates from
the server's live /openapi.json (the package `pathlab_client` on PYTHONPATH):
upload a world (JSON) and a map, submit an experiment with typed parameters and
a robot, follow it to done, read it back typed, page its runs (with the outcome
filter and `matched`), read Pareto fronts, t-tests, stats and a plot, plan a
run, evaluate a path, ask a path on the map, cancel a second experiment. Every
typed answer is held to what the same request gives over plain HTTP (urllib):
its `to_dict()` must be that JSON. Prints one JSON object for the Rust side.

Usage: openapi_client_flow.py BASE_URL TOKEN WORLD_JSON
"""
import json
import sys
import time
import urllib.request

from pathlab_client import AuthenticatedClient
from pathlab_client.api.experiments import (
    cancel_experiment,
    get_experiment,
    list_experiments,
    submit_experiment,
)
from pathlab_client.api.maps import create_map, plan_path
from pathlab_client.api.planning import evaluate, plan
from pathlab_client.api.plots import paths_plot
from pathlab_client.api.results import list_runs, pareto, stats, ttests
from pathlab_client.api.worlds import create_world, get_world, list_worlds
from pathlab_client.models import (
    EvaluateBody,
    ExperimentSpec,
    MetricSet,
    OccupancyMap,
    Outcome,
    Params,
    PathBody,
    PlanBody,
    PlannerConfig,
    PlannerName,
    RobotProfile,
    SimConfig,
    Status,
    World,
)

BASE, TOKEN, WORLD_FILE = sys.argv[1], sys.argv[2], sys.argv[3]


def raw(method, path, body=None):
    """The same request over plain HTTP: (status, JSON or bytes)."""
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(BASE + path, data=data, method=method)
    req.add_header("Authorization", f"Bearer {TOKEN}")
    if data is not None:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            status, content, kind = r.status, r.read(), r.headers.get("content-type", "")
    except urllib.error.HTTPError as e:
        status, content, kind = e.code, e.read(), e.headers.get("content-type", "")
    return status, (json.loads(content) if "json" in kind else content)


def same(name, typed, path, method="GET", body=None, status=200, timed=()):
    """Holds a typed answer to the plain HTTP one; returns the JSON. `timed`:
    top-level keys that measure wall time (two runs of one plan differ there)."""
    assert typed.status_code == status, f"{name}: {typed.status_code} {typed.content[:300]!r}"
    assert typed.parsed is not None, f"{name}: the client parsed nothing"
    got, want = typed.parsed.to_dict(), raw(method, path, body)
    assert want[0] == status, f"{name}: plain HTTP gave {want[0]}"
    for key in timed:
        assert isinstance(got.pop(key), (int, float)) and key in want[1], f"{name}: {key}"
        want[1].pop(key)
    assert got == want[1], f"{name}: typed {got!r:.400} != plain {want[1]!r:.400}"
    return got


def main():
    client = AuthenticatedClient(base_url=BASE, token=TOKEN, timeout=120)
    out = {}

    # Worlds: the built-ins, then one uploaded as a typed World.
    same("list_worlds", list_worlds.sync_detailed(client=client), "/v1/worlds")
    with open(WORLD_FILE) as f:
        world = World.from_dict(dict(json.load(f), name="py-world"))
    created = create_world.sync_detailed(client=client, body=world)
    assert created.status_code == 201, created.content
    assert created.parsed.id == "py-world"
    same("get_world", get_world.sync_detailed("py-world", client=client), "/v1/worlds/py-world")

    # A map as typed JSON: 20 x 10 cells of 0.1 m, a wall at column 10, rows 0..6.
    cells = [0] * 200
    for y in range(7):
        cells[y * 20 + 10] = 100
    grid = OccupancyMap(name="py-room", resolution=0.1, origin=[-1.0, -0.5, 0.0],
                        width=20, height=10, data=cells)
    made = create_map.sync_detailed(client=client, body=grid)
    assert made.status_code == 201, made.content
    assert (made.parsed.width, made.parsed.height) == (20, 10)

    # An experiment with typed parameters (two of the newer sim fields among
    # them) and a robot; followed to done and read back typed.
    spec = ExperimentSpec(
        worlds=["py-world"],
        planners=[PlannerName.ASTAR, PlannerName.PSOFS],
        runs=3,
        seed=7,
        robot=RobotProfile.BURGER,
        params=Params(
            sim=SimConfig(safety_margin=0.05, command_latency=0.05, lidar_offset=0.02),
            planner=PlannerConfig(population=8, iterations=10),
        ),
    )
    submitted = submit_experiment.sync_detailed(client=client, body=spec)
    assert submitted.status_code == 202, submitted.content
    eid = submitted.parsed.id
    for _ in range(600):
        view = get_experiment.sync_detailed(eid, client=client)
        if view.parsed.status in (Status.DONE, Status.FAILED, Status.CANCELLED):
            break
        time.sleep(0.2)
    assert view.parsed.status == Status.DONE, view.parsed.status
    got = same("get_experiment", view, f"/v1/experiments/{eid}")
    assert got["spec"]["params"]["sim"]["command_latency"] == 0.05
    listed = same("list_experiments", list_experiments.sync_detailed(client=client),
                  "/v1/experiments")
    assert eid in [e["id"] for e in listed["experiments"]]

    # Runs, two a page, followed to the end; then only those that reached.
    runs, cursor = [], None
    while True:
        kw = {"limit": 2} if cursor is None else {"limit": 2, "cursor": cursor}
        page = list_runs.sync_detailed(eid, client=client, **kw)
        query = "limit=2" + ("" if cursor is None else f"&cursor={cursor}")
        body = same("list_runs", page, f"/v1/experiments/{eid}/runs?{query}")
        runs += body["runs"]
        assert body["matched"] == 6, body["matched"]
        cursor = body.get("next")
        if not cursor:
            break
    reached = list_runs.sync_detailed(eid, client=client, outcome=Outcome.REACHED, limit=100)
    body = same("list_runs outcome", reached,
                f"/v1/experiments/{eid}/runs?outcome=reached&limit=100")
    assert body["matched"] == len(body["runs"])
    assert all(r["outcome"] == "reached" for r in body["runs"])
    out["reached"] = body["matched"]
    out["experiment"] = {"id": eid, "runs": runs}

    # Summaries and a plot.
    same("pareto", pareto.sync_detailed(eid, client=client, metrics=MetricSet.EXACT),
         f"/v1/experiments/{eid}/pareto?metrics=exact")
    same("ttests", ttests.sync_detailed(eid, client=client, reference=PlannerName.PSOFS),
         f"/v1/experiments/{eid}/ttests?reference=psofs")
    same("stats", stats.sync_detailed(eid, client=client), f"/v1/experiments/{eid}/stats")
    svg = paths_plot.sync_detailed(eid, client=client, world="py-world")
    assert svg.status_code == 200 and b"<svg" in svg.content[:500], svg.content[:200]
    assert svg.content == raw("GET", f"/v1/experiments/{eid}/plots/paths.svg?world=py-world")[1]

    # One run now, a path scored, a path on the map.
    body = PlanBody(world="easy", planner=PlannerName.ASTAR, seed=3, trajectory=False)
    answer = same("plan", plan.sync_detailed(client=client, body=body), "/v1/plan", "POST",
                  body.to_dict(), timed=["wall_ms"])
    out["plan"] = answer
    path = [[-4.5, -4.5], [0.0, -4.5], [4.5, 4.5]]
    body = EvaluateBody(world="easy", path=path)
    out["evaluate"] = same("evaluate", evaluate.sync_detailed(client=client, body=body),
                           "/v1/evaluate", "POST", body.to_dict())
    body = PathBody(map_="py-room", start=[-0.5, 0.0], goal=[0.5, 0.0], occupied_threshold=30)
    out["path"] = same("plan_path", plan_path.sync_detailed(client=client, body=body),
                       "/v1/paths", "POST", body.to_dict(), timed=["micros"])

    # A second, longer experiment cancelled while it runs.
    long = ExperimentSpec(worlds=["hard"], planners=[PlannerName.PSOFS_PLUS], runs=200, seed=9)
    submitted = submit_experiment.sync_detailed(client=client, body=long)
    assert submitted.status_code == 202, submitted.content
    second = submitted.parsed.id
    cancelled = cancel_experiment.sync_detailed(second, client=client)
    assert cancelled.status_code == 200, cancelled.content
    assert cancelled.parsed.status == Status.CANCELLED, cancelled.parsed.status
    same("get cancelled", get_experiment.sync_detailed(second, client=client),
         f"/v1/experiments/{second}")
    out["cancelled"] = second
    print(json.dumps(out))


if __name__ == "__main__":
    main()
