"""Schemathesis hooks for tests/it/contract.rs.

Every request the fuzzer sends is schema-valid or deliberately invalid; either way
its validity is kept. Two things are changed.

Which worlds: a made-up world id is a valid string that names no world, refused
with 422 (submission) or 404 (plan, evaluate) as documented. So that valid
submissions, plans and evaluations also get past that and the stateful walk
(submit -> get -> runs -> pareto -> ttests -> plots -> cancel) has experiments to
walk, a schema-valid body that names worlds by id names built-in ones.

Which map: likewise a path query names the one map tests/it/contract.rs stores.

Cost: a valid experiment or plan
may ask for a 10^6 s simulated run with 4096 LiDAR beams, which is legal and would
just take minutes. Before a call, numbers inside `params` that lie within their
valid range but above a cheap ceiling are lowered to that ceiling (a valid value
stays valid, an invalid one is left as it is), so every run the fuzzer starts ends
in well under a second.
"""

import os

import schemathesis
from schemathesis.core.parameters import ParameterLocation

# field -> (lowest valid value that is still cheap, highest cheap value)
SIM_CEILINGS = {
    "time_limit": 20.0,
    "stuck_time": 10.0,
    "beams": 180,
    "max_decisions": 100,
    "range_max": 6.0,
    "scan_rate_hz": 10.0,
}
SIM_FLOORS = {
    # Smaller values multiply the number of steps or cells.
    "dt": 0.02,
    "map_resolution": 0.05,
}
PLANNER_CEILINGS = {
    "population": 20,
    "iterations": 30,
    "via_points": 4,
    "spline_samples": 8,
}
# The schema's own bounds, so that a value outside them is left invalid.
SCHEMA_MAX = {"beams": 4096, "population": 1000, "iterations": 1000,
              "via_points": 16, "spline_samples": 64, "max_decisions": 2**32 - 1}


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _cheapen(section, ceilings, floors):
    if not isinstance(section, dict):
        return
    for key, ceiling in ceilings.items():
        v = section.get(key)
        if _number(v) and ceiling < v <= SCHEMA_MAX.get(key, float("inf")):
            section[key] = type(v)(ceiling) if isinstance(v, int) else float(ceiling)
    for key, floor in floors.items():
        v = section.get(key)
        if _number(v) and 0 < v < floor:
            section[key] = floor


def _cheapen_body(body):
    if not isinstance(body, dict):
        return
    params = body.get("params")
    if isinstance(params, dict):
        _cheapen(params.get("sim"), SIM_CEILINGS, SIM_FLOORS)
        _cheapen(params.get("planner"), PLANNER_CEILINGS, {})
    # Without a time limit a run may take the default 600 s of simulated time in a
    # large world the fuzzer made up; 20 s is plenty for every built-in world.
    # (An explicit null is the defaults too, and is treated as absent.)
    if body.get("params") is None:
        body["params"] = {}
    params = body["params"]
    if isinstance(params, dict):
        if params.get("sim") is None:
            params["sim"] = {}
        sim = params["sim"]
        if isinstance(sim, dict) and "time_limit" not in sim:
            sim["time_limit"] = 20.0
        # The Jackals' profiles scan 720 beams 50 times a second up to 30 m
        # (BARN's UST-10) or 1081 at 40 Hz up to 10 m (the kinematic one):
        # where the body leaves them to the profile, the cheap values stand in.
        if isinstance(sim, dict) and body.get("robot") in ("jackal", "jackal_kinematic"):
            for key in ("beams", "scan_rate_hz", "range_max"):
                sim.setdefault(key, SIM_CEILINGS[key])


BUILT_IN = ["easy", "medium", "hard"]


def _body_is_positive(case):
    meta = case.meta
    if meta is None:
        return False
    body = meta.components.get(ParameterLocation.BODY)
    mode = body.mode if body is not None else meta.generation.mode
    return mode.is_positive


# The server's --max-runs, set by tests/it/contract.rs.
MAX_RUNS = int(os.environ.get("PATHLAB_MAX_RUNS", "12"))


def _known_worlds(case):
    body = case.body
    if not isinstance(body, dict) or not _body_is_positive(case):
        return
    worlds = body.get("worlds")
    if isinstance(worlds, list) and worlds:
        # One built-in world, and few enough runs that worlds x planners x runs
        # stays within the server's limit (more is refused with 422, as documented).
        body["worlds"] = ["easy"]
        planners = body.get("planners")
        seeds = body.get("seeds")
        repeats = 1
        if isinstance(seeds, list) and seeds:
            # Each seed repeats the experiment: keep two at most.
            body["seeds"] = seeds[:2]
            repeats = len(body["seeds"])
        if isinstance(planners, list) and planners:
            per_run = len(planners) * repeats
            body["runs"] = max(1, min(int(body.get("runs", 20)), MAX_RUNS // per_run))
    if isinstance(body.get("world"), str):
        body["world"] = BUILT_IN[len(body["world"]) % len(BUILT_IN)]


def _known_map(case):
    """A path query names the map tests/it/contract.rs stored (5 x 5 m from the
    origin), so that valid queries get past 404 to the search."""
    body = case.body
    if isinstance(body, dict) and _body_is_positive(case) and isinstance(body.get("map"), str):
        body["map"] = "fuzz-map"


@schemathesis.hook
def before_call(context, case, kwargs):
    if case.method.upper() == "POST" and case.path == "/v1/paths":
        _known_map(case)
    if case.method.upper() == "POST" and case.path in ("/v1/experiments", "/v1/plan", "/v1/evaluate"):
        _known_worlds(case)
        if case.path != "/v1/evaluate":
            _cheapen_body(case.body)
