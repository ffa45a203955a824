"""Scenarios as pure functions of time, and their loading from files and options."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shared.targets.camera_tracker import DelayLine
from shared.targets.loading import ScenarioError, load_scenario, scenario_from_options


def test_static_and_shifts_jump_at_their_times():
    assert np.allclose(scenario_from_options("static", {}).position(12.0), (0.45, 0.0, 0.25))
    s = scenario_from_options("shifts", {"positions": [(0, 0, 0), (1, 0, 0)], "times": [0, 2]})
    assert s.position(1.999).tolist() == [0, 0, 0]
    assert s.position(2.0).tolist() == [1, 0, 0]
    assert s.position(-1.0).tolist() == [0, 0, 0]


def test_line_moves_at_its_speed_and_bounces():
    s = scenario_from_options("line", {"start": (0, 0, 0), "end": (1, 0, 0), "speed": 0.5})
    assert np.allclose(s.position(1.0), (0.5, 0, 0))
    assert np.allclose(s.position(3.0), (0.5, 0, 0))  # on the way back
    stop = scenario_from_options(
        "line", {"start": (0, 0, 0), "end": (1, 0, 0), "speed": 0.5, "repeat": "stop"}
    )
    assert np.allclose(stop.position(3.0), (1, 0, 0))


def test_circle_keeps_its_radius_and_speed():
    s = scenario_from_options(
        "circle", {"center": (1, 2, 3), "radius": 0.2, "speed": 0.1, "normal": (0, 1, 0)}
    )
    t = np.linspace(0, 5, 501)
    x = np.array([s.position(ti) for ti in t])
    assert np.allclose(np.linalg.norm(x - (1, 2, 3), axis=1), 0.2)
    assert np.allclose(x[:, 1], 2.0)  # in the plane normal to y
    speed = np.linalg.norm(np.diff(x, axis=0), axis=1) / np.diff(t)
    assert np.allclose(speed, 0.1, rtol=1e-3)


def test_random_walk_is_seeded_and_stays_in_its_box():
    options = {"start": (0, 0, 0), "lower": (-0.1,) * 3, "upper": (0.1,) * 3, "sigma": 0.2}
    a = scenario_from_options("random-walk", {**options, "seed": 1})
    b = scenario_from_options("random-walk", {**options, "seed": 1})
    c = scenario_from_options("random-walk", {**options, "seed": 2})
    late_first = b.position(3.0)  # asked out of order: the same path
    pa = np.array([a.position(t) for t in np.arange(0, 3.01, 0.02)])
    assert np.array_equal(pa[-1], late_first)
    assert not np.array_equal(pa[-1], c.position(3.0))
    assert np.all(np.abs(pa) <= 0.1) and np.ptp(pa[:, 0]) > 0.05


def test_delay_line_holds_values_back():
    line = DelayLine(latency_ns=50)
    line.push(0, "a")
    line.push(20, "b")
    assert line.due(49) == []
    assert line.due(70) == ["a", "b"]


@pytest.mark.parametrize(
    "text, message",
    [
        ("kind: shifts\npositions: [[0, 0, 0]]\n", "shifts scenario: missing field 'times'"),
        ("positions: [[0, 0, 0]]\n", "missing field 'kind'"),
        ("kind: spiral\n", "unknown kind 'spiral'; known kinds: static, shifts"),
        ('{"kind": "circle", "center": [0, 0, 0], "radius": 0.1}', "missing field 'speed'"),
        ("kind: line\nstart: [0, 0, 0]\nend: [0, 0, 0]\nspeed: 1\n", "same point"),
    ],
)
def test_bad_scenario_files_name_the_problem(tmp_path: Path, text: str, message: str):
    path = tmp_path / ("s.json" if text.startswith("{") else "s.yaml")
    path.write_text(text)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(path)


def test_with_a_task_the_scenarios_centre_on_its_target():
    import argparse

    from services.tracker.main import add_arguments, build_scenario
    from shared.robots.tasks import get_task

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    task = get_task("icub_pingpong")
    static = build_scenario(parser.parse_args(["--task", "icub_pingpong"]))
    assert np.allclose(static.position(0.0), task.target_position)
    assert static.orientation == task.target_orientation
    shifts = build_scenario(parser.parse_args(["--task", "katana_brick", "--scenario", "shifts"]))
    ends = get_task("katana_brick").target_position
    assert np.allclose(shifts.position(10.0), ends)
    assert all(p[2] == ends[2] for p in shifts.positions)  # the container stays on the table
    moved = build_scenario(parser.parse_args(["--task", "katana_brick", "--position", "1,2,3"]))
    assert moved.position(0.0).tolist() == [1, 2, 3]
