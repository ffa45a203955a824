"""The DMP baseline (Hoffmann et al. 2009 form, Table VI): reproduction and goal changes."""

from __future__ import annotations

import numpy as np
import pytest

from shared.ds.dmp import DMP
from shared.eval.pingpong import pingpong_3d
from shared.eval.trajectory_metrics import path_length
from shared.motion.profiles import min_jerk


def curved_demo(n: int = 400, duration: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """A smooth 2-D curve from (-10, 5) to (0, 0), minimum-jerk timed, at rest at both ends."""
    t = np.linspace(0.0, duration, n)
    p = min_jerk(t / duration)
    x = np.stack([-10.0 + 10.0 * p, 5.0 * (1 - p) + 6.0 * np.sin(np.pi * p)], axis=1)
    return t, x


def interp(t_query: np.ndarray, t: np.ndarray, X: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(t_query, t, X[:, k]) for k in range(X.shape[1])], axis=1)


def test_reproduces_its_demonstration_within_one_percent_of_path_length():
    t, X = curved_demo()
    dmp = DMP(n_basis=50).fit(X, t)
    assert dmp.weights_.shape == (50, 2)
    tt, Y, V = dmp.rollout(dt=0.01, duration=dmp.tau_)
    err = np.linalg.norm(Y - interp(tt, t, X), axis=1)
    assert err.max() < 0.01 * path_length(X)
    assert Y.shape == V.shape == (len(tt), 2)


def test_goal_change_before_start_and_online():
    t, X = curved_demo()
    dmp = DMP().fit(X, t)
    new_goal = np.array([4.0, -3.0])
    _, Y, _ = dmp.rollout(goal=new_goal, dt=0.01, duration=3 * dmp.tau_)
    assert np.linalg.norm(Y[-1] - new_goal) < 0.05

    def moving_goal(time: float) -> np.ndarray:  # the target jumps mid-motion
        return X[-1] if time < 0.5 * dmp.tau_ else new_goal

    _, Y2, _ = dmp.rollout(goal=moving_goal, dt=0.01, duration=3 * dmp.tau_)
    assert np.linalg.norm(Y2[-1] - new_goal) < 0.05
    half = int(0.5 * dmp.tau_ / 0.01)
    np.testing.assert_allclose(Y2[:half], _rollout_default(dmp)[:half], atol=1e-9)


def _rollout_default(dmp: DMP) -> np.ndarray:
    return dmp.rollout(dt=0.01, duration=3 * dmp.tau_)[1]


def test_closed_loop_step_matches_rollout_and_phase_is_not_reindexed():
    t, X = curved_demo()
    dmp = DMP().fit(X, t)
    _, Y, _ = dmp.rollout(dt=0.01, duration=1.0)
    dmp.reset()
    steps = [dmp.step(0.01)[0] for _ in range(100)]
    np.testing.assert_allclose(np.array(steps), Y[1:], atol=1e-9)
    s_before = dmp.phase_
    dmp.set_goal([3.0, 3.0])
    dmp.step(0.01, x=np.array([-5.0, 0.0]))  # pushed: position replaced, phase runs on
    assert dmp.phase_ < s_before
    assert np.isclose(dmp.phase_, np.exp(-dmp.alpha_s * 1.01 / dmp.tau_))


def test_critical_damping_and_batch_rollout():
    t, X = curved_demo()
    dmp = DMP(stiffness=100.0).fit(X, t)
    assert dmp.damping_ == pytest.approx(20.0)
    starts = np.array([[-10.0, 5.0], [-8.0, 8.0], [-12.0, 2.0]])
    _, Y, _ = dmp.rollout(starts, dt=0.01, duration=3 * dmp.tau_)
    assert Y.shape[0] == 3
    np.testing.assert_allclose(Y[:, -1], np.zeros((3, 2)), atol=0.05)
    _, y0, _ = dmp.rollout(starts[1], dt=0.01, duration=3 * dmp.tau_)
    np.testing.assert_allclose(Y[1], y0, atol=1e-12)


def test_several_demonstrations_are_pooled_and_3d_works():
    t, X = curved_demo()
    X3 = np.column_stack([X, np.linspace(1, 0, len(t))])
    dmp = DMP().fit([X3, X3 * 1.05], [t, t * 1.1])
    assert dmp.n_dims_ == 3
    assert dmp.tau_ == pytest.approx(2.0 * 1.05)
    _, Y, _ = dmp.rollout(dt=0.01, duration=3 * dmp.tau_)
    assert np.linalg.norm(Y[-1] - X3[-1]) < 0.05


def test_bad_input():
    with pytest.raises(ValueError, match="time stamps"):
        DMP().fit(np.zeros((10, 2)))
    with pytest.raises(ValueError, match="NaN"):
        DMP().fit(np.full((10, 2), np.nan), dt=0.1)
    with pytest.raises(RuntimeError, match="not fitted"):
        DMP().rollout(np.zeros(2))


def test_fits_a_noisy_3d_pingpong_demonstration():
    demo = pingpong_3d(n_demos=1, seed=1)[0]
    np.testing.assert_allclose(demo.x[-1], 0.0)
    dmp = DMP().fit(demo.x, demo.t)
    tt, Y, _ = dmp.rollout(dt=0.01, duration=dmp.tau_)
    err = np.linalg.norm(Y - interp(tt, demo.t, demo.x), axis=1)
    assert err.max() < 0.01 * path_length(demo.x)
