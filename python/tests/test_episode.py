"""pathlab.Episode over the Simulate stream: a run driven from Python, and one
stored in an experiment's slot beside pathlab's own planner."""

from __future__ import annotations

import math

import pytest

import pathlab
from pathlab.v1 import pathlab_pb2 as pb


def toward_goal(ep: pathlab.Episode | pathlab.Lane) -> tuple[float, float]:
    ahead, left = ep.goal()
    bearing = math.atan2(left, ahead)
    return (0.2 if abs(bearing) < 0.5 else 0.0), 2.0 * bearing


def test_an_episode_runs_to_its_end_and_gives_the_record(client: pathlab.Client) -> None:
    with client.episode("easy", "mine", seed=5) as ep:
        assert ep.opened.world == "easy" and ep.opened.seed == 5
        assert ep.params.sim.dt == pytest.approx(0.05)
        first = ep.observation
        assert first is not None and first.t == 0.0
        t = first.t
        while not ep.over:
            obs = ep.drive(*toward_goal(ep))
            if obs is not None:
                assert obs.t == pytest.approx(t + ep.params.sim.dt)
                t = obs.t
        record = ep.record
        assert record is not None and record.planner == "mine" and record.world == "easy"
        assert record.outcome != pb.OUTCOME_UNSPECIFIED
        assert record.trajectory and record.sim_time_s == pytest.approx(t + ep.params.sim.dt, abs=1e-9)
        assert ep.stored_in is None


def test_the_same_seed_and_commands_make_the_same_run(client: pathlab.Client) -> None:
    def run() -> bytes:
        with client.episode("medium", "mine", seed=9, run_index=2) as ep:
            for _ in range(200):
                if ep.over:
                    break
                ep.drive(*toward_goal(ep))
            if not ep.over:
                ep.give_up("stuck", "the test is over")
            assert ep.record is not None
            ep.record.wall_ms = 0
            return ep.record.SerializeToString()

    assert run() == run()


def test_an_experiments_external_planner_fills_its_runs(client: pathlab.Client) -> None:
    exp = client.submit(["easy"], ["astar"], external=["mine"], runs=2, seed=4)
    assert exp.external == ["mine"] and exp.progress.planned == 4
    for i in range(2):
        with client.episode("easy", "mine", experiment_id=exp.id, run_index=i) as ep:
            assert ep.opened.run_index == i
            while not ep.over:
                ep.drive(*toward_goal(ep))
            assert ep.stored_in == exp.id
    done = client.wait(exp.id)
    assert done.status == "done" and done.progress.done == 4
    assert sorted(r.planner for r in client.runs(exp.id)) == ["astar", "astar", "mine", "mine"]
    # A slot filled once is not filled again.
    with pytest.raises(pathlab.EpisodeError) as e:
        client.episode("easy", "mine", experiment_id=exp.id, run_index=0)
    assert e.value.code.name == "FAILED_PRECONDITION" and "stored already" in e.value.details


def test_refusals_name_the_field(client: pathlab.Client) -> None:
    with pytest.raises(pathlab.EpisodeError) as e:
        client.episode("atlantis", "mine")
    assert e.value.code.name == "NOT_FOUND" and "atlantis" in e.value.details
    with pytest.raises(pathlab.EpisodeError) as e:
        client.episode("easy", "my planner")
    assert e.value.code.name == "INVALID_ARGUMENT" and "open.planner" in e.value.details
    ep = client.episode("easy", "mine")
    with pytest.raises(pathlab.EpisodeError) as e:
        ep.drive(float("nan"), 0.0)
    assert "command.velocity.linear" in e.value.details


def test_lanes_of_one_stream_run_as_episodes_alone(client: pathlab.Client) -> None:
    cases = [("easy", 5), ("medium", 9), ("hard", 2)]

    def alone(world: str, seed: int) -> bytes:
        with client.episode(world, "mine", seed=seed) as ep:
            while not ep.over:
                ep.drive(*toward_goal(ep))
            assert ep.record is not None
            ep.record.wall_ms = 0
            return ep.record.SerializeToString()

    with client.episodes() as batch:
        lanes = [batch.lane(i * 20) for i in range(len(cases))]
        for lane, (world, seed) in zip(lanes, cases):
            lane.open(world, "mine", seed=seed)
        batch.flush()
        assert [lane.opened.world for lane in lanes] == [w for w, _ in cases]
        steps = 0
        while not all(lane.over for lane in lanes):
            for lane in lanes:
                if not lane.over:
                    lane.drive(*toward_goal(lane))
            batch.flush()
            steps += 1
        for lane, (world, seed) in zip(lanes, cases):
            assert lane.record is not None and lane.record.world == world
            lane.record.wall_ms = 0
            assert lane.record.SerializeToString() == alone(world, seed), world
        assert steps == max(lane.steps for lane in lanes)


def test_a_lanes_refusal_names_the_lane(client: pathlab.Client) -> None:
    with client.episodes() as batch:
        with pytest.raises(ValueError, match="lane 64"):
            batch.lane(64)
        with pytest.raises(RuntimeError, match="lane 3 has no run"):
            batch.lane(3).post(pb.DriveCommand(hold=True))
        batch.lane(0).open("easy", "mine")
        batch.lane(1).open("nowhere", "mine")
        with pytest.raises(pathlab.EpisodeError) as e:
            batch.flush()
        assert e.value.code.name == "NOT_FOUND" and "lanes[1] (lane 1)" in e.value.details
