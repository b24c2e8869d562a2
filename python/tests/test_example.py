"""The book's example, run as written (docs/simulate-stream.md): the gap
follower on the 25 calibration worlds, 10 runs a world, beside dwa and
psofs-fast, against the session's server (PATHLAB_GRPC / PATHLAB_URL)."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pathlab

from conftest import REPO


def test_the_gap_follower_is_benchmarked_beside_dwa(server: pathlab.Server, client: pathlab.Client,
                                                     calibration: str) -> None:
    env = dict(os.environ, PATHLAB_GRPC=server.address.grpc, PATHLAB_URL=server.address.url or "")
    out = subprocess.run(
        [sys.executable, "python/examples/gap_follow.py", "../shared/data/barn-calibration", "--runs", "10"],
        cwd=REPO, env=env, capture_output=True, text=True, timeout=1800,
    )
    assert out.returncode == 0, out.stderr
    print(out.stdout)
    lines = out.stdout.splitlines()
    exp_id = re.match(r"experiment ([0-9a-f]+): 25 worlds, 10 runs each", lines[0]).group(1)  # type: ignore[union-attr]
    exp = client.get(exp_id)
    assert exp.status == "done" and exp.progress.done == 750 and exp.external == ["gap"]
    # What it printed is the service's BARN report and t-test summary.
    printed = {m.group(1): (float(m.group(2)), float(m.group(3)))
               for m in (re.match(r"\s*(\S+): success ([\d.]+), BARN score ([\d.]+)", l) for l in lines) if m}
    report = {s.planner: s for s in client.barn(exp_id).summary}
    assert set(printed) == {"dwa", "psofs-fast", "gap"} == set(report)
    for planner, (success, score) in printed.items():
        assert report[planner].runs == 250
        assert f"{report[planner].success:.3f}" == f"{success:.3f}"
        assert f"{report[planner].mean_score:.4f}" == f"{score:.4f}"
    assert [l for l in lines if l.startswith("dwa better in")] == list(
        client.ttests(exp_id, reference="dwa").summary.text
    )
    # The dashboard's page has BARN's table with gap's line beside dwa's.
    page = client.get_text(f"/experiments/{exp_id}")
    assert "<td>gap</td>" in page and "<td>dwa</td>" in page
    assert lines[-1] == f"dashboard: {client.dashboard(exp_id)}"
