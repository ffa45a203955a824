"""Closed-loop runs against demonstrations and each other (shared.eval.robot_runs)."""

from __future__ import annotations

import numpy as np
import pytest

from shared.eval.robot_runs import (
    at_times,
    box_distance,
    deviation,
    metrics_against_demos,
    object_boxes,
    plane_grid,
)
from shared.robots.scene import SceneObject


def _arc(t: np.ndarray) -> np.ndarray:
    s = t / t[-1]
    return np.column_stack([np.cos(np.pi * s), np.sin(np.pi * s), 0.2 * s])


def test_a_run_on_other_ticks_is_resampled_at_the_demonstration_times():
    t = np.linspace(0, 2, 101)
    run_t = 5.0 + np.linspace(0, 2.5, 90)  # its own clock, going on past the demonstration
    x = np.column_stack([run_t, 2 * run_t])
    got = at_times(run_t, x, t)
    assert np.allclose(got[:, 0], 5.0 + t) and np.allclose(got[:, 1], 10.0 + 2 * t)
    held = at_times(run_t, x, np.array([10.0]))  # past the run's end: its last sample
    assert np.allclose(held, x[-1])


def test_a_run_equal_to_its_demonstration_scores_zero_and_errors_scale_with_the_unit():
    t = np.linspace(0, 2, 201)
    demo = _arc(t)
    exact = metrics_against_demos([(t, demo)], [(t, demo)])
    assert all(value == pytest.approx(0.0, abs=1e-12) for value in exact.values())
    off = demo + [0.01, 0.0, 0.0]
    in_m = metrics_against_demos([(t, off)], [(t, demo)])
    in_cm = metrics_against_demos([(t, off)], [(t, demo)], scale=100)
    assert in_m["MPP"] == pytest.approx(
        0.01 / np.sum(np.linalg.norm(np.diff(demo, axis=0), axis=1))
    )
    assert in_cm["MPP"] == pytest.approx(in_m["MPP"])  # a ratio: no unit
    assert in_cm["APP"] == pytest.approx(100 * in_m["APP"])  # a squared length over a length
    assert in_m["MPV"] == pytest.approx(0.0, abs=1e-9)  # a constant offset has no velocity


def test_deviation_is_the_largest_distance_to_the_reference_path():
    reference = np.column_stack([np.linspace(0, 1, 11), np.zeros(11), np.zeros(11)])
    bumped = reference.copy()
    bumped[5, 2] = 0.03
    assert deviation(bumped, reference) == pytest.approx(0.03)
    assert deviation(reference[::2], reference) == pytest.approx(0.0)


def test_plane_grid_and_distances_to_the_scene_objects():
    grid = plane_grid(np.array([0.0, -1.0]), np.array([1.0, 1.0]), 0.5, 3)
    assert grid.shape == (9, 3) and np.all(grid[:, 2] == 0.5)
    assert {tuple(p) for p in grid[:, :2]} >= {(0.0, -1.0), (1.0, 1.0), (0.5, 0.0)}
    boxes = object_boxes(
        [
            SceneObject("brick", "box", (0.2, 0.2, 0.2), (0.0, 0.0, 0.1)),
            SceneObject("ball", "sphere", (0.05,), (1.0, 0.0, 0.5)),
        ]
    )
    d = box_distance(np.array([[0.0, 0.0, 0.1], [0.0, 0.0, 0.5], [1.0, 0.0, 0.6]]), boxes)
    assert d == pytest.approx([0.0, 0.3, 0.05])
    assert box_distance(np.zeros(3), []) == np.inf
