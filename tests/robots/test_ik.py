"""Velocity IK: direction kept under velocity limits, limits avoided, positions solved."""

from __future__ import annotations

import numpy as np

from shared.robots import Kinematics, get_robot
from shared.robots.ik import (
    IKOptions,
    JointLimits,
    clamped_step,
    ik_step,
    scale_to_limits,
    solve_position,
)


def test_scaling_keeps_the_direction_and_respects_every_limit() -> None:
    q_dot = np.array([4.0, -1.0, 0.5])
    limit = np.array([1.0, 1.0, 1.0])
    scaled = scale_to_limits(q_dot, limit)
    assert np.all(np.abs(scaled) <= limit + 1e-12)
    np.testing.assert_allclose(scaled / np.linalg.norm(scaled), q_dot / np.linalg.norm(q_dot))


def test_step_moves_the_end_effector_along_the_requested_velocity() -> None:
    spec = get_robot("kuka_iiwa")
    kinematics = Kinematics(spec)
    q = np.array(spec.home)
    x, J = kinematics.fk_jacobian(q)
    v = np.array([0.05, -0.02, 0.03])
    dt = 0.02
    q_dot = ik_step(J, v, q, q, JointLimits.of(spec), dt)
    moved = kinematics.fk(q + q_dot * dt) - x
    np.testing.assert_allclose(moved / dt, v, atol=2e-3)


def test_step_never_crosses_a_position_limit() -> None:
    spec = get_robot("kuka_iiwa")
    limits = JointLimits.of(spec)
    q = limits.upper - 0.06  # just inside the margin
    J = Kinematics(spec).jacobian(q)
    q_dot = ik_step(J, np.array([1.0, 1.0, 1.0]), q, q, limits, 0.02)
    assert np.all(q + q_dot * 0.02 <= limits.upper - 0.05 + 1e-12)


def test_solve_position_reaches_a_reachable_point() -> None:
    spec = get_robot("panda")
    kinematics = Kinematics(spec)
    q_goal = np.array(spec.home) + 0.2
    target = kinematics.fk(q_goal)
    solution = solve_position(kinematics, target, np.array(spec.home))
    assert solution.error < 1e-4
    np.testing.assert_allclose(kinematics.fk(solution.q), target, atol=1e-4)


def test_a_joint_clamped_at_its_limit_leaves_the_task_to_the_others() -> None:
    spec = get_robot("kuka_iiwa")
    kinematics = Kinematics(spec)
    limits = JointLimits.of(spec)
    q = np.array(spec.home)
    q[3] = limits.lower[3] + 0.051  # the elbow just inside its margin
    J = kinematics.jacobian(q)
    # A velocity whose plain solution drives the elbow further toward its limit.
    for v in np.array([[0.1, 0, 0], [-0.1, 0, 0], [0, 0, 0.1], [0, 0, -0.1]]):
        plain = np.linalg.pinv(J) @ v
        if plain[3] < 0:
            break
    q_dot = ik_step(J, v, q, q, limits, 0.02)
    assert q[3] + q_dot[3] * 0.02 >= limits.lower[3] + 0.05 - 1e-12
    achieved = J @ q_dot
    assert achieved @ v / (np.linalg.norm(achieved) * np.linalg.norm(v)) > 0.999


def test_the_position_step_stops_a_clamped_joint_and_keeps_the_task_exact() -> None:
    """`clamped_step` (the same clamping loop, clamped joints stopped): a step that would
    push the elbow past its limit leaves the elbow where it is and the others do the task."""
    spec = get_robot("kuka_iiwa")
    kinematics = Kinematics(spec)
    limits = JointLimits.of(spec)
    q = np.array(spec.home)
    q[3] = limits.lower[3] + 0.01
    J = kinematics.jacobian(q)
    v = next(
        v for v in 0.05 * np.vstack([np.eye(3), -np.eye(3)]) if (np.linalg.pinv(J) @ v)[3] < -0.01
    )
    options = IKOptions(null_gain=0.0)
    step = clamped_step(J, v, q, q, limits.lower, limits.upper, options)
    assert step[3] == 0.0
    np.testing.assert_allclose(J @ step, v, atol=1e-6)
