"""Table IV metrics on small hand-computed cases."""

import numpy as np
import pytest

from shared.eval.table_iv import METRIC_NAMES, table_iv_metrics
from shared.eval.trajectory_metrics import path_length


def test_path_length_is_the_sum_of_segment_lengths():
    assert path_length(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]])) == pytest.approx(6.0)
    assert path_length(np.array([1.0, -1.0, 2.0])) == pytest.approx(5.0)


def test_one_trajectory_by_hand():
    true = [np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])]  # length 2
    learned = [np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])]  # errors 0, 1, 0
    m = table_iv_metrics(learned, true, learned, true)
    assert m["MPP"] == pytest.approx(1 * 1 / 2)
    assert m["CPP"] == pytest.approx(1 / 2)
    assert m["APP"] == pytest.approx(1 * 1 / (3 * 2))
    assert [m[k] for k in ("MPV", "APV", "CPV")] == [m[k] for k in ("MPP", "APP", "CPP")]


def test_two_trajectories_by_hand():
    true = [np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), np.array([[0.0, 0.0], [0.0, 3.0]])]
    learned = [np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]), np.array([[0.0, 0.0], [0.0, 1.0]])]
    # errors 0, 1, 0 | 0, 2; total length 5, M = 5, R = 2, sum of squares 5
    m = table_iv_metrics(learned, true, learned, true)
    assert m["MPP"] == pytest.approx(2 * 2 / 5)
    assert m["CPP"] == pytest.approx(5 / 5)
    assert m["APP"] == pytest.approx(2 * 5 / (5 * 5))


def test_velocities_use_their_own_path_length():
    x = [np.array([[0.0], [1.0], [2.0]])]
    v_true = [np.array([[1.0], [1.0], [0.0]])]  # velocity path length 1
    v_learned = [np.array([[1.0], [0.5], [0.0]])]  # errors 0, 0.5, 0
    m = table_iv_metrics(x, x, v_learned, v_true)
    assert m["MPP"] == m["APP"] == m["CPP"] == 0.0
    assert m["MPV"] == pytest.approx(0.5)
    assert m["CPV"] == pytest.approx(0.25)
    assert m["APV"] == pytest.approx(0.25 / 3)
    assert set(m) == set(METRIC_NAMES)


def test_mismatched_shapes_are_rejected():
    with pytest.raises(ValueError):
        table_iv_metrics(
            [np.zeros((3, 2))], [np.zeros((4, 2))], [np.zeros((3, 2))], [np.zeros((4, 2))]
        )
