"""`ik_step_batch` equals `ik_step` robot by robot on each paper arm, at random postures,
at the joint limits (where the clamping loop runs several passes) and near singularities
(where the damping is on)."""

from __future__ import annotations

import numpy as np
import pytest

from shared.robots import Kinematics, get_robot
from shared.robots.ik import IKOptions, JointLimits, ik_step, ik_step_batch

ARMS = ("katana", "hoap3", "icub")
DT = 0.02


def postures(kinematics: Kinematics, rng: np.random.Generator, n: int = 40) -> np.ndarray:
    """Random postures, a quarter of them on (or just inside) a limit on some joints, and
    the 6 least manipulable of 2000 random ones (near a singularity: the damping is on)."""
    limits = JointLimits.of(kinematics.spec)
    q = rng.uniform(limits.lower, limits.upper, size=(n, kinematics.spec.dof))
    at_limit = rng.random(q.shape) < 0.3
    edge = np.where(rng.random(q.shape) < 0.5, limits.lower, limits.upper)
    inside = np.where(edge == limits.lower, 1.0, -1.0) * rng.choice([0.0, 0.04, 0.051], q.shape)
    q[: n // 4] = np.where(at_limit, edge + inside, q)[: n // 4]
    candidates = rng.uniform(limits.lower, limits.upper, size=(2000, kinematics.spec.dof))
    worst = np.argsort([manipulability(kinematics.jacobian(c)) for c in candidates])[:6]
    return np.vstack([q, candidates[worst]])


def manipulability(J: np.ndarray) -> np.ndarray:
    return np.sqrt(np.maximum(np.linalg.det(J @ np.swapaxes(J, -1, -2)), 0.0))


@pytest.mark.parametrize("arm", ARMS)
def test_batch_equals_one_by_one(arm: str) -> None:
    rng = np.random.default_rng(ARMS.index(arm))
    spec = get_robot(arm)
    kinematics = Kinematics(spec)
    q = postures(kinematics, rng)
    home = np.array(spec.home)
    J = np.stack([kinematics.jacobian(row) for row in q])
    v = rng.normal(scale=0.3, size=(len(q), 3))  # fast enough to hit velocity limits too
    for velocity_scale, options in [(1.0, IKOptions()), (0.3, IKOptions(null_gain=2.0))]:
        limits = JointLimits.of(spec, velocity_scale)
        batch = ik_step_batch(J, v, q, home, limits, DT, options)
        one_by_one = np.stack(
            [ik_step(J[i], v[i], q[i], home, limits, DT, options) for i in range(len(q))]
        )
        np.testing.assert_allclose(batch, one_by_one, rtol=0, atol=1e-9)


def test_the_cases_the_batch_is_checked_on_occur() -> None:
    """The postures above do clamp joints, do scale to velocity limits and do reach the
    damped region: otherwise the equality test would not cover those branches."""
    rng = np.random.default_rng(0)
    spec = get_robot("icub")
    kinematics = Kinematics(spec)
    q = postures(kinematics, rng)
    limits = JointLimits.of(spec)
    options = IKOptions()
    J = np.stack([kinematics.jacobian(row) for row in q])
    assert (manipulability(J) < options.manipulability_threshold).any()
    v = rng.normal(scale=0.3, size=(len(q), 3))
    home = np.array(spec.home)
    q_dot = ik_step_batch(J, v, q, home, limits, DT, options)
    unlimited = JointLimits(np.full(spec.dof, -np.inf), np.full(spec.dof, np.inf), limits.velocity)
    free = ik_step_batch(J, v, q, home, unlimited, DT, options)
    assert (np.abs(q_dot - free) > 1e-6).any(axis=1).sum() >= 3  # the clamping loop acted
    assert np.isclose(np.max(np.abs(q_dot) / limits.velocity, axis=1), 1.0).any()  # scaled


def test_an_empty_batch() -> None:
    spec = get_robot("katana")
    q_home = np.array(spec.home)
    empty = ik_step_batch(
        np.zeros((0, 3, spec.dof)),
        np.zeros((0, 3)),
        np.zeros((0, spec.dof)),
        q_home,
        JointLimits.of(spec),
        DT,
    )
    assert empty.shape == (0, spec.dof)
