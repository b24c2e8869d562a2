"""The whole flow over gRPC through the typed stubs `grpcio-tools` generates
from proto/ (the modules `pathlab.v1.pathlab_pb2` and `..._pb2_grpc` on
PYTHONPATH): create a world and a map, submit an experiment with typed
parameters (newer SimParams fields among them) and a robot, watch it to done
(ExperimentProgress), read it back, page its runs (outcome filter, `matched`),
read Pareto fronts, t-tests and stats, plan a run, evaluate a path, ask a path
on the map, cancel a second experiment. Each answer is held to what the same
request gives over REST (plain HTTP). Prints one JSON object, in REST's terms,
for the Rust side.

Usage: grpc_stubs_flow.py GRPC_HOST:PORT REST_BASE_URL TOKEN WORLD_JSON
"""
import json
import sys
import urllib.request

import grpc
from pathlab.v1 import pathlab_pb2 as pb
from pathlab.v1 import pathlab_pb2_grpc as rpc

TARGET, BASE, TOKEN, WORLD_FILE = sys.argv[1:5]
AUTH = (("authorization", f"Bearer {TOKEN}"),)


def rest(method, path, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(BASE + path, data=data, method=method)
    req.add_header("Authorization", f"Bearer {TOKEN}")
    if data is not None:
        req.add_header("Content-Type", "application/json")
    with urllib.request.urlopen(req, timeout=120) as r:
        return json.loads(r.read())


def point(p):
    return pb.Point(x=p[0], y=p[1])


def points(ps):
    return [[p.x, p.y] for p in ps]


def enum_name(value, enum, prefix):
    return enum.Name(value).removeprefix(prefix).lower()


def same_run(msg, rest_run, timed=False):
    """A gRPC Run against REST's record of the same run."""
    got = {
        "world": msg.world,
        "planner": msg.planner,
        "run_index": msg.run_index,
        "seed": msg.seed,
        "outcome": enum_name(msg.outcome, pb.Outcome, "OUTCOME_"),
        "path": points(msg.path),
        "sim_time_s": msg.sim_time_s,
        "length_ratio": msg.length_ratio if msg.HasField("length_ratio") else None,
        "paper": {"length": msg.paper.length, "smoothness": msg.paper.smoothness,
                  "safety": msg.paper.safety if msg.paper.HasField("safety") else None},
        "steps": msg.stats.steps,
        "decisions": msg.stats.decisions,
    }
    want = {k: rest_run.get(k) for k in got if k not in ("steps", "decisions")}
    want["paper"] = {k: rest_run["paper"].get(k) for k in ("length", "smoothness", "safety")}
    want["steps"] = rest_run["stats"]["steps"]
    want["decisions"] = rest_run["stats"]["decisions"]
    assert got == want, f"run differs: {got!r:.300} != {want!r:.300}"
    if not timed:
        assert msg.wall_ms == rest_run["wall_ms"]


def main():
    channel = grpc.insecure_channel(TARGET)
    worlds = rpc.WorldsStub(channel)
    maps = rpc.MapsStub(channel)
    experiments = rpc.ExperimentsStub(channel)
    planning = rpc.PlanningStub(channel)
    paths = rpc.PathsStub(channel)
    out = {}

    # A world as a typed message.
    with open(WORLD_FILE) as f:
        w = json.load(f)
    def box(b):
        return pb.OrientedBox(center=point(b["center"]), width=b["size"][0], height=b["size"][1],
                              yaw=b["yaw"])

    world = pb.World(
        name="py-world",
        bounds=pb.Bounds(min=point(w["bounds"]["min"]), max=point(w["bounds"]["max"])),
        start=point(w["start"]),
        goal=point(w["goal"]),
        obstacles=[box(b) for b in w["obstacles"]],
        walls=[box(b) for b in w["walls"]],
    )
    entry = worlds.CreateWorld(pb.CreateWorldRequest(world=world), metadata=AUTH)
    assert entry.id == "py-world" and not entry.builtin
    stored = rest("GET", "/v1/worlds/py-world")["world"]
    assert points(entry.world.obstacles[i].center for i in range(len(w["obstacles"]))) == \
        [b["center"] for b in stored["obstacles"]]

    # A 20 x 10 map, cells as bytes: a wall at column 10, rows 0..6.
    cells = bytearray(200)
    for y in range(7):
        cells[y * 20 + 10] = 100
    grid = pb.OccupancyGrid(
        name="py-room",
        info=pb.MapMetaData(resolution=0.1, width=20, height=10, origin=pb.Point(x=-1.0, y=-0.5)),
        data=bytes(cells),
    )
    maps.CreateMap(pb.CreateMapRequest(map=grid), metadata=AUTH)
    assert rest("GET", "/v1/maps/py-room")["data"] == list(cells)

    # The experiment, typed, watched to done.
    submitted = experiments.Submit(pb.SubmitRequest(
        worlds=["py-world"], planners=["astar", "psofs"], runs=3, seed=7,
        robot=pb.ROBOT_BURGER,
        params=pb.Params(
            sim=pb.SimParams(safety_margin=0.05, command_latency=0.05, lidar_offset=0.02),
            planner=pb.PlannerParams(population=8, iterations=10),
        ),
    ), metadata=AUTH)
    eid = submitted.id
    last = None
    for progress in experiments.Watch(pb.GetExperimentRequest(id=eid), timeout=300):
        assert progress.id == eid
        last = progress
    assert last.status == pb.EXPERIMENT_STATUS_DONE, last
    assert (last.progress.done, last.progress.planned) == (6, 6)
    got = experiments.Get(pb.GetExperimentRequest(id=eid))
    view = rest("GET", f"/v1/experiments/{eid}")
    assert enum_name(got.status, pb.ExperimentStatus, "EXPERIMENT_STATUS_") == view["status"]
    assert got.progress.done == view["progress"]["done"]
    assert got.spec.params.sim.command_latency == view["spec"]["params"]["sim"]["command_latency"]

    # Runs, two a page; then only those that reached, with `matched`.
    runs, cursor = [], ""
    while True:
        page = experiments.ListRuns(pb.ListRunsRequest(id=eid, limit=2, cursor=cursor))
        query = "limit=2" + (f"&cursor={cursor}" if cursor else "")
        want = rest("GET", f"/v1/experiments/{eid}/runs?{query}")
        assert page.matched == want["matched"] == 6
        assert len(page.runs) == len(want["runs"])
        for msg, r in zip(page.runs, want["runs"]):
            same_run(msg, r)
        runs += want["runs"]
        cursor = page.next
        assert cursor == (want.get("next") or "")
        if not cursor:
            break
    reached = experiments.ListRuns(pb.ListRunsRequest(id=eid, outcome=pb.OUTCOME_REACHED))
    want = rest("GET", f"/v1/experiments/{eid}/runs?outcome=reached")
    assert reached.matched == want["matched"] == len(reached.runs)
    out["reached"] = reached.matched
    out["experiment"] = {"id": eid, "runs": runs}

    # Summaries: the same fronts and t-tests as REST.
    fronts = experiments.GetParetoFront(pb.ParetoRequest(id=eid, metrics=pb.METRIC_SET_EXACT))
    want = rest("GET", f"/v1/experiments/{eid}/pareto?metrics=exact")
    assert len(fronts.fronts) == len(want["fronts"]) > 0
    tt = experiments.GetTTests(pb.TTestsRequest(id=eid, reference="psofs"))
    want = rest("GET", f"/v1/experiments/{eid}/ttests?reference=psofs")
    assert tt.reference == want["reference"] == "psofs"
    assert len(tt.rows) == len(want["rows"])
    st = experiments.GetStats(pb.TTestsRequest(id=eid))
    want = rest("GET", f"/v1/experiments/{eid}/stats")
    assert len(st.rows) == len(want["rows"]) > 0

    # One run now, a path scored, a path on the map.
    run = planning.Plan(pb.PlanRequest(world_id="easy", planner="astar", seed=3), metadata=AUTH)
    want = rest("POST", "/v1/plan", {"world": "easy", "planner": "astar", "seed": 3})
    same_run(run, want, timed=True)
    out["plan"] = {"path": points(run.path)}
    path = [[-4.5, -4.5], [0.0, -4.5], [4.5, 4.5]]
    scored = planning.Evaluate(pb.EvaluateRequest(world_id="easy", path=[point(p) for p in path]),
                               metadata=AUTH)
    want = rest("POST", "/v1/evaluate", {"world": "easy", "path": path})
    assert scored.paper.length == want["paper"]["length"]
    assert scored.exact.clearance == want["exact"]["clearance"]
    answer = paths.Plan(pb.PathRequest(map="py-room", start=pb.Point(x=-0.5, y=0.0),
                                       goal=pb.Point(x=0.5, y=0.0), occupied_threshold=30),
                       metadata=AUTH)
    want = rest("POST", "/v1/paths", {"map": "py-room", "start": [-0.5, 0.0],
                                      "goal": [0.5, 0.0], "occupied_threshold": 30.0})
    assert points(answer.path) == want["path"] and answer.length == want["length"]
    out["path"] = {"path": points(answer.path)}

    # A second, longer experiment cancelled while it runs.
    second = experiments.Submit(pb.SubmitRequest(worlds=["hard"], planners=["psofs+"], runs=200,
                                                 seed=9), metadata=AUTH)
    cancelled = experiments.Cancel(pb.GetExperimentRequest(id=second.id), metadata=AUTH)
    assert cancelled.status == pb.EXPERIMENT_STATUS_CANCELLED, cancelled.status
    assert rest("GET", f"/v1/experiments/{second.id}")["status"] == "cancelled"
    out["cancelled"] = second.id
    print(json.dumps(out))


if __name__ == "__main__":
    main()
