"""The load generator's replay, payloads and task file, and the scaling verdicts."""

import json

import numpy as np
import pytest

from shared.bench.runtime.loadgen import (
    REACH,
    Latencies,
    LoadTask,
    Replay,
    controller_args,
    state_payload,
)
from shared.bench.runtime.scaling import Point, max_robots
from shared.bus.messages import JointState


def test_replay_walks_each_path_forth_and_back_short_of_its_end():
    path = np.arange(20, dtype=float)[:, None] * np.ones((1, 3))
    replay = Replay([path], phase_ticks=0)
    n = int(len(path) * REACH)
    seen = [replay.q(0, k)[0] for k in range(4 * n)]
    assert max(seen) == n - 1 and min(seen) == 0  # never the converged end of the path
    assert seen[: 2 * n - 1] == [*range(n), *range(n - 2, -1, -1)]
    assert np.all(np.abs(np.diff(seen)) == 1)  # one posture per tick, no jump at the turn


def test_robots_take_paths_in_turn_and_are_phase_shifted():
    a, b = np.zeros((10, 2)), np.ones((10, 2))
    replay = Replay([a, b], phase_ticks=3)
    assert replay.q(0, 0)[0] == 0 and replay.q(1, 0)[0] == 1 and replay.q(2, 0)[0] == 0
    ramp = Replay([np.arange(10.0)[:, None]], phase_ticks=3)
    assert ramp.q(1, 0)[0] == 3 and ramp.q(2, 0)[0] == 6


def test_a_path_of_one_posture_is_refused():
    with pytest.raises(ValueError, match="two postures"):
        Replay([np.zeros((1, 3))])


def test_state_payload_is_a_joint_state():
    q = np.array([0.1, -0.25, 1e-9])
    names = ["a", "b", "c"]
    state = JointState.model_validate_json(state_payload(json.dumps(names), q, 123, 7))
    assert state.names == names and state.position == q.tolist() and state.velocity == []
    assert state.header.stamp_ns == 123 and state.header.seq == 7


def test_latencies_are_arrival_minus_the_answered_stamp():
    latencies = Latencies()
    latencies.on_payload(json.dumps({"state_stamp_ns": 1000, "names": []}).encode(), 4000)
    assert latencies.samples_ns == [3000]


def test_load_task_round_trips_and_moves_each_robot_target(tmp_path):
    task = LoadTask(
        ["j1", "j2"], [np.eye(2), np.ones((3, 2))], np.array([1.0, 2, 3]), np.array([0, 0, 0, 1.0])
    )
    task.save(tmp_path / "t.json")
    back = LoadTask.load(tmp_path / "t.json")
    assert back.joint_names == task.joint_names
    assert all(np.array_equal(p, q) for p, q in zip(back.paths, task.paths, strict=True))
    assert np.allclose(back.target(2, 1.5), [1.0, 5.0, 3.0])


def test_controller_args_name_each_robot_and_its_target():
    assert controller_args("icub", 2) == [
        "--robot", "icub:r000", "--target", "t000", "--robot", "icub:r001", "--target", "t001",
    ]  # fmt: skip


def _point(robots, batch, missed, lateness_ms):
    return Point(robots, batch, 500, missed, 1.0, 2.0, lateness_ms, 20.0, robots, {}, 0, 0)


def test_max_robots_is_the_largest_run_holding_50hz():
    points = [
        _point(1, True, 0, 0.2),
        _point(10, True, 0, 0.9),
        _point(50, True, 0, 1.5),  # late: does not hold
        _point(100, True, 3, 0.5),  # missed ticks: does not hold
        _point(50, False, 0, 0.5),
    ]
    assert max_robots(points, batch=True) == 10
    assert max_robots(points, batch=False) == 50
    assert max_robots([_point(1, True, 1, 0.1)]) == 0
    assert points[0].as_dict()["holds_50hz"] is True


def test_a_point_with_no_tick_or_no_run_did_not_hold_and_is_reported():
    """A machine too slow for a point gives a point that did not hold, not a crash."""
    from shared.bench.results.scaling import robots
    from shared.bench.runtime.plan import _point_cell

    empty = Point(200, True, 0, 0, None, None, None, None, 0, {"count": 0}, 0, 0)
    failed = Point.failed(400, True, "RuntimeError: the controller wrote no status")
    assert not empty.holds_50hz and empty.missed_share == 1.0 and not failed.holds_50hz
    points = [_point(1, True, 0, 0.2), _point(1, False, 0, 0.2), empty, failed]
    assert max_robots(points) == 1
    assert _point_cell(empty.as_dict()) == "no tick ran (did not hold)"
    assert _point_cell(failed.as_dict()).startswith("not measured (RuntimeError")
    scaling = {
        "arm": "icub",
        "seconds_per_point": 10.0,
        "points": [p.as_dict() for p in points],
        "max_robots_at_50hz": max_robots(points),
        "max_robots_at_50hz_without_batching": max_robots(points, batch=False),
        "max_robots_compute_p50_under_period": 1,
        "max_robots_compute_p50_under_period_without_batching": 1,
    }
    table = robots({"scaling": scaling, "provenance": {}}).table
    assert "not measured: RuntimeError: the controller wrote no status" in table
