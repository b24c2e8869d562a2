"""pathlab.Client against a real `pathlab serve`: an experiment submitted,
followed to its end, and its summaries; the t-tests held to SciPy's."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

import pathlab
from pathlab.v1 import pathlab_pb2 as pb


def test_an_experiment_is_submitted_followed_and_summarised(client: pathlab.Client) -> None:
    exp = client.submit(["easy"], ["astar", "psofs"], runs=4, seed=3)
    assert exp.progress.planned == 8 and exp.planners == ["astar", "psofs"]
    seen = list(client.watch(exp.id))
    assert seen[-1].done == 8 and all(a.done <= b.done for a, b in zip(seen, seen[1:]))
    done = client.wait(exp.id)
    assert done.status == "done" and done.over
    runs = client.runs(exp.id)
    assert sorted((r.planner, r.run_index) for r in runs) == [(p, i) for p in ("astar", "psofs") for i in range(4)]
    fronts = client.pareto(exp.id)
    assert {f.planner for f in fronts.fronts} == {"astar", "psofs"}
    # The REST resource says the same.
    rest = client.get_json(f"/v1/experiments/{exp.id}/pareto")
    assert sorted((f["planner"], f["front"]) for f in rest["fronts"]) == sorted(
        (f.planner, list(f.front)) for f in fronts.fronts
    )
    csv = client.runs_csv(exp.id)
    assert len(csv.strip().splitlines()) == 9

    # Welch's t-test of the paths' lengths, as SciPy computes it.
    stats = pytest.importorskip("scipy.stats")
    tests = client.ttests(exp.id, reference="psofs")
    row = next(r for r in tests.rows if r.metric == pb.METRIC_LENGTH and r.opponent == "astar")
    length = {p: [r.paper.length for r in runs if r.planner == p] for p in ("astar", "psofs")}
    expected = stats.ttest_ind(length["psofs"], length["astar"], equal_var=False)
    assert row.welch.t == pytest.approx(expected.statistic, rel=1e-9)
    assert row.welch.p == pytest.approx(expected.pvalue, rel=1e-6)
    assert tests.summary.reference == "psofs"


def test_refusals_name_what_is_wrong(client: pathlab.Client) -> None:
    with pytest.raises(pathlab.ApiError) as e:
        client.submit(["easy"], ["warp"])
    assert e.value.code == "INVALID_ARGUMENT" and "warp" in e.value.message
    with pytest.raises(pathlab.ApiError) as e:
        client.submit(["easy"], ["astar"], external=["dwa"])
    assert "dwa" in e.value.message
    with pytest.raises(pathlab.ApiError) as e:
        client.get("nope")
    assert e.value.code == "NOT_FOUND"
    with pytest.raises(ValueError, match="robot 'husky'"):
        client.submit(["easy"], ["astar"], robot="husky")


def test_the_service_is_found_from_the_environment_or_started(server: pathlab.Server) -> None:
    env = dict(os.environ, PATHLAB_GRPC=server.address.grpc, PATHLAB_URL=server.address.url or "")
    probe = "import pathlab; c = pathlab.Client(); print(c.address.grpc, c.get_json('/healthz')['status'])"
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split()[0] == server.address.grpc
    # With neither address, the client starts a server of its own.
    for name in ("PATHLAB_GRPC", "PATHLAB_URL", "PATHLAB_TOKEN"):
        env.pop(name, None)
    env["PATHLAB_BIN"] = pathlab._service.binary()
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
    address, status = out.stdout.split()
    assert address != server.address.grpc and status == "ok"
