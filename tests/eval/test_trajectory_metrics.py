"""Each trajectory metric on a case small enough to compute by hand."""

from __future__ import annotations

import numpy as np
import pytest

from shared.eval import trajectory_metrics as tm


def test_rmse_per_point_then_mean():
    pred = np.array([[1.0, 0.0], [0.0, 0.0]])
    true = np.array([[0.0, 0.0], [3.0, 4.0]])
    # point 1: sqrt((1 + 0) / 2); point 2: sqrt((9 + 16) / 2)
    expected = (np.sqrt(0.5) + np.sqrt(12.5)) / 2
    assert tm.rmse(pred, true) == pytest.approx(expected)


def test_e_dot_angles():
    pred = np.array([[1.0, 0.0], [0.0, 2.0], [-1.0, 0.0]])
    true = np.array([[5.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    # cos = 1, 0, -1  ->  |1 - cos| = 0, 1, 2
    assert tm.e_dot(pred, true) == pytest.approx(1.0)


def test_dtw_hand_case():
    A = np.array([[0.0], [1.0], [2.0]])
    B = np.array([[0.0], [2.0]])
    # best path (0,0)-(1,0 or 1,1)-(2,1): 0 + 1 + 0 = 1
    assert tm.dtw_distance(A, B) == pytest.approx(1.0)
    assert tm.dtw_distance(B, A) == pytest.approx(1.0)
    assert tm.dtw_distance(A, A) == 0.0


def test_dtw_matches_the_textbook_recursion_with_window():
    rng = np.random.default_rng(3)
    A, B = rng.normal(size=(25, 2)), rng.normal(size=(40, 2))
    for window in (0, 3, 20, None):
        w = max(25, 40) if window is None else max(window, 15)
        D = np.full((26, 41), np.inf)
        D[0, 0] = 0.0
        for i in range(1, 26):
            for j in range(max(1, i - w), min(40, i + w) + 1):
                c = np.linalg.norm(A[i - 1] - B[j - 1])
                D[i, j] = c + min(D[i - 1, j], D[i, j - 1], D[i - 1, j - 1])
        assert tm.dtw_distance(A, B, window) == pytest.approx(D[25, 40])


def test_swept_error_area_of_parallel_lines_and_padding():
    A = np.column_stack([np.linspace(0, 4, 5), np.zeros(5)])
    B = A + [0.0, 2.0]
    assert tm.swept_error_area(A, B) == pytest.approx(8.0)  # 4 long, 2 apart
    # B stops at (1, 2) after two samples and is held there.
    B_short = B[:2]
    area = tm.swept_error_area(A, B_short)
    # first quad (0,0),(1,0),(1,2),(0,2): 2; then three triangles from (1, 2) over unit
    # segments of the x axis, each of base 1 and height 2: 1 each
    assert area == pytest.approx(2.0 + 1.0 + 1.0 + 1.0)


def test_hausdorff():
    A = np.array([[0.0, 0.0], [1.0, 0.0]])
    B = np.array([[0.0, 1.0], [1.0, 0.0], [3.0, 0.0]])
    # farthest B point from A: (3,0) at 2; farthest A point from B: (0,0) at 1
    assert tm.hausdorff_distance(A, B) == pytest.approx(2.0)


def test_goal_reaching_metrics():
    X = np.array([[0.0, 0.0], [2.0, 0.0], [3.0, 0.0], [2.5, 0.0], [2.0, 0.0], [2.0, 0.0]])
    goal = np.array([2.0, 0.0])
    assert tm.final_error(X, goal) == 0.0
    assert tm.overshoot(X, goal) == pytest.approx(1.0)
    assert tm.overshoot(X[:2], goal) == 0.0
    # a start beyond the goal along the given direction is not an overshoot with a radius
    hook = np.array([[3.0, 3.0], [0.0, 0.0], [1.0, 0.0], [2.2, 0.0], [2.0, 0.0]])
    assert tm.overshoot(hook, goal, direction=[1.0, 0.0]) == pytest.approx(1.0)
    assert tm.overshoot(hook, goal, direction=[1.0, 0.0], radius=1.5) == pytest.approx(0.2)
    # within 0.6 of the goal from sample 3 on (2.5 is 0.5 away): t = 3 * dt
    assert tm.time_to_target(X, goal, dt=0.1, tol=0.6) == pytest.approx(0.3)
    assert tm.time_to_target(X[:3], goal, dt=0.1, tol=0.6) == np.inf
    assert tm.converged(X, goal, tol=1e-3)


def test_curvature_of_a_circle_and_jerk_of_a_cubic():
    dt = 1e-3
    t = np.arange(0, 2 * np.pi, dt)
    circle = 3.0 * np.column_stack([np.cos(t), np.sin(t)])
    kappa = tm.curvature(circle, dt)
    np.testing.assert_allclose(kappa[5:-5], 1 / 3.0, rtol=1e-4)
    assert tm.max_curvature(circle, dt) == pytest.approx(1 / 3.0, rel=2e-3)
    s = np.arange(0, 1, dt)
    cubic = np.column_stack([s**3, np.zeros_like(s)])  # jerk is 6 everywhere
    assert tm.rms_jerk(cubic[10:-10], dt) == pytest.approx(6.0, rel=0.05)


def test_approach_direction_deviation():
    goal = np.zeros(2)
    from_left = np.column_stack([np.linspace(-5, 0, 51), np.zeros(51)])
    from_below = np.column_stack([np.zeros(51), np.linspace(-5, 0, 51)])
    np.testing.assert_allclose(tm.approach_direction(from_left, goal, 1.0), [1.0, 0.0])
    assert tm.approach_deviation_deg(from_left, from_below, goal, 1.0) == pytest.approx(90.0)
    assert tm.approach_deviation_deg(from_left, from_left, goal, 1.0) == pytest.approx(0.0)
    assert tm.path_length(from_left) == pytest.approx(5.0)
