"""Velocity-level inverse kinematics: damped least squares with a null-space posture term.

One step maps a desired end-effector velocity to joint velocities:
    q_dot = J#(v) + (I - J# J) k_null (q_home - q),   J# = J^T (J J^T + lambda^2 I)^-1,
where lambda grows near singularities (Nakamura and Hanafusa's manipulability-based
damping); a joint that would cross a position limit within one step is clamped and the
others solve the task again; then the whole vector is scaled so that every joint
respects its velocity limit: the direction of motion is kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.robots.catalogue import RobotSpec
from shared.robots.kinematics import Kinematics


@dataclass(frozen=True)
class IKOptions:
    damping_max: float = 0.05  # lambda at a singularity, m
    manipulability_threshold: float = 1e-3  # below this, damping ramps up
    null_gain: float = 0.5  # 1/s, toward the home posture
    limit_margin: float = 0.05  # rad kept from each position limit


@dataclass(frozen=True)
class JointLimits:
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray

    @classmethod
    def of(cls, spec: RobotSpec, velocity_scale: float = 1.0) -> JointLimits:
        return cls(
            lower=np.array([j.lower for j in spec.joints]),
            upper=np.array([j.upper for j in spec.joints]),
            velocity=np.array([j.velocity for j in spec.joints]) * velocity_scale,
        )


def damped_pinv(J: np.ndarray, options: IKOptions = IKOptions()) -> np.ndarray:
    """J# with damping that grows as the manipulability sqrt(det(J J^T)) falls."""
    JJt = J @ J.T
    w = np.sqrt(max(np.linalg.det(JJt), 0.0))
    ratio = min(w / options.manipulability_threshold, 1.0)
    damping2 = (1.0 - ratio) ** 2 * options.damping_max**2
    return J.T @ np.linalg.solve(JJt + damping2 * np.eye(J.shape[0]), np.eye(J.shape[0]))


def scale_to_limits(q_dot: np.ndarray, velocity_limit: np.ndarray) -> np.ndarray:
    """Scale the whole vector (not each joint) so that |q_dot_i| <= limit_i."""
    ratio = np.max(np.abs(q_dot) / velocity_limit)
    return q_dot / ratio if ratio > 1.0 else q_dot


def avoid_position_limits(
    q: np.ndarray, q_dot: np.ndarray, limits: JointLimits, dt: float, margin: float
) -> np.ndarray:
    """Stop each joint's motion toward a limit it would pass (less the margin) within dt."""
    lower = limits.lower + margin
    upper = limits.upper - margin
    room_up = np.maximum(upper - q, 0.0) / dt
    room_down = np.maximum(q - lower, 0.0) / dt
    return np.clip(q_dot, -room_down, room_up)


def ik_step(
    J: np.ndarray,
    v: np.ndarray,
    q: np.ndarray,
    q_home: np.ndarray,
    limits: JointLimits,
    dt: float,
    options: IKOptions = IKOptions(),
) -> np.ndarray:
    """Joint velocities that realise the end-effector velocity `v` for one period `dt`.

    A joint that would pass a position limit is clamped there and the task is solved
    again by the other joints (a clamping loop, after Raunhardt and Boulic), so the end
    effector keeps its direction as long as the free joints can still produce it.
    """
    n = J.shape[1]
    free = np.ones(n, dtype=bool)
    q_dot = np.zeros(n)
    posture = options.null_gain * (q_home - q)
    for _ in range(n):
        J_free = J * free
        J_pinv = damped_pinv(J_free, options)
        null = (np.eye(n) - J_pinv @ J_free) * free[:, None]
        wanted = J_pinv @ (v - J @ (q_dot * ~free)) + null @ (posture * free)
        wanted[~free] = q_dot[~free]
        allowed = avoid_position_limits(q, wanted, limits, dt, options.limit_margin)
        clamped = free & (allowed != wanted)
        q_dot = allowed
        if not clamped.any():
            break
        free &= ~clamped
    return scale_to_limits(q_dot, limits.velocity)


@dataclass(frozen=True)
class IKSolution:
    q: np.ndarray
    error: float  # m, distance from the target at the end
    iterations: int


def solve_position(
    kinematics: Kinematics,
    target: np.ndarray,
    q0: np.ndarray,
    *,
    tolerance: float = 1e-4,
    max_iterations: int = 200,
    gain: float = 0.8,
    options: IKOptions = IKOptions(),
) -> IKSolution:
    """A joint posture that puts the end effector at `target`, by repeated `ik_step`s.

    Limits are respected (velocity limits do not apply to this offline solve).
    """
    spec = kinematics.spec
    limits = JointLimits.of(spec)
    free = JointLimits(limits.lower, limits.upper, np.full(spec.dof, np.inf))
    q_home = np.asarray(spec.home, dtype=float)
    q = np.asarray(q0, dtype=float).copy()
    error = np.inf
    for iteration in range(1, max_iterations + 1):
        x, J = kinematics.fk_jacobian(q)
        delta = np.asarray(target, dtype=float) - x
        error = float(np.linalg.norm(delta))
        if error <= tolerance:
            return IKSolution(q, error, iteration - 1)
        q = q + ik_step(J, gain * delta, q, q_home, free, 1.0, options)
    return IKSolution(q, error, max_iterations)
