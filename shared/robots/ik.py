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


def damped_pinv_batch(J: np.ndarray, options: IKOptions = IKOptions()) -> np.ndarray:
    """`damped_pinv` of each of the stacked Jacobians J (N, m, n): (N, n, m)."""
    Jt = np.swapaxes(J, -1, -2)
    JJt = J @ Jt
    w = np.sqrt(np.maximum(np.linalg.det(JJt), 0.0))
    ratio = np.minimum(w / options.manipulability_threshold, 1.0)
    damping2 = (1.0 - ratio) ** 2 * options.damping_max**2
    eye = np.eye(J.shape[-2])
    # One LAPACK solve per robot, as damped_pinv does, so the results agree to rounding.
    return Jt @ np.linalg.solve(
        JJt + damping2[:, None, None] * eye, np.broadcast_to(eye, JJt.shape)
    )


def scale_to_limits_batch(q_dot: np.ndarray, velocity_limit: np.ndarray) -> np.ndarray:
    """`scale_to_limits` of each row of q_dot (N, n): each robot's vector keeps its direction."""
    ratio = np.max(np.abs(q_dot) / velocity_limit, axis=-1, keepdims=True)
    return np.where(ratio > 1.0, q_dot / np.maximum(ratio, 1.0), q_dot)


def _clamping_pass(
    J: np.ndarray,
    v: np.ndarray,
    q: np.ndarray,
    posture: np.ndarray,
    q_dot: np.ndarray,
    free: np.ndarray,
    limits: JointLimits,
    dt: float,
    options: IKOptions,
) -> tuple[np.ndarray, np.ndarray]:
    """One pass of `ik_step`'s clamping loop for N robots: (allowed q_dot, newly clamped)."""
    n = J.shape[-1]
    J_free = J * free[:, None, :]
    J_pinv = damped_pinv_batch(J_free, options)
    null = (np.eye(n) - J_pinv @ J_free) * free[:, :, None]
    held = q_dot * ~free  # the clamped joints keep their (clamped) velocity
    task = v - np.einsum("nij,nj->ni", J, held)
    wanted = np.einsum("nij,nj->ni", J_pinv, task) + np.einsum("nij,nj->ni", null, posture * free)
    wanted = np.where(free, wanted, q_dot)
    allowed = avoid_position_limits(q, wanted, limits, dt, options.limit_margin)
    return allowed, free & (allowed != wanted)


def ik_step_batch(
    J: np.ndarray,
    v: np.ndarray,
    q: np.ndarray,
    q_home: np.ndarray,
    limits: JointLimits,
    dt: float,
    options: IKOptions = IKOptions(),
) -> np.ndarray:
    """`ik_step` for N robots of one kind at once: J (N, 3, dof), v (N, 3), q and q_home
    (N, dof) -> (N, dof) joint velocities, equal to `ik_step` robot by robot.

    The clamping loop runs on masks: each pass solves again only the robots that clamped
    a joint in the previous one (the others have reached their fixed point and keep it).
    """
    J, v, q = (np.asarray(a, dtype=float) for a in (J, v, q))
    N, n = q.shape
    if N == 1:  # for one robot the stacked calls cost twice the plain loop (~90 vs 45 us)
        home = np.broadcast_to(q_home, q.shape)[0]
        return ik_step(J[0], v[0], q[0], home, limits, dt, options)[None]
    free = np.ones((N, n), dtype=bool)
    q_dot = np.zeros((N, n))
    posture = options.null_gain * (np.broadcast_to(q_home, q.shape) - q)
    active = np.arange(N)  # robots whose clamping loop has not reached its fixed point
    for _ in range(n):
        allowed, clamped = _clamping_pass(
            J[active],
            v[active],
            q[active],
            posture[active],
            q_dot[active],
            free[active],
            limits,
            dt,
            options,
        )
        q_dot[active] = allowed
        free[active] &= ~clamped
        active = active[clamped.any(axis=1)]
        if active.size == 0:
            break
    return scale_to_limits_batch(q_dot, limits.velocity)


# For the offline solve, each iteration is a whole step: a strong pull toward home or a
# large step leaves the linearisation and can throw the solution far from the target.
SOLVE_OPTIONS = IKOptions(null_gain=0.05, limit_margin=0.02)


@dataclass(frozen=True)
class IKSolution:
    q: np.ndarray
    error: float  # m, distance from the target at the end
    iterations: int


def clamped_step(
    J: np.ndarray,
    v: np.ndarray,
    q: np.ndarray,
    q_home: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    options: IKOptions,
) -> np.ndarray:
    """An IK step that leaves out the joints it would push past a limit and solves again
    with the others (Jacobian clamping), so the task part of the step stays exact where
    clipping would distort it."""
    free = np.ones(len(q), dtype=bool)
    step = np.zeros(len(q))
    for _ in range(len(q)):
        Jf = J * free
        J_pinv = damped_pinv(Jf, options)
        null = (np.eye(len(q)) - J_pinv @ Jf) * free[:, None] * free[None, :]
        step = J_pinv @ v + null @ (options.null_gain * (q_home - q))
        after = q + step
        over = free & ((after > upper) | (after < lower))
        if not over.any():
            break
        free &= ~over
    return np.clip(q + step, np.minimum(lower, q), np.maximum(upper, q)) - q


def solve_position(
    kinematics: Kinematics,
    target: np.ndarray,
    q0: np.ndarray,
    *,
    tolerance: float = 1e-4,
    max_iterations: int = 200,
    gain: float = 0.8,
    max_step: float = 0.2,
    options: IKOptions = SOLVE_OPTIONS,
) -> IKSolution:
    """A joint posture that puts the end effector at `target`, by clamped damped
    least-squares steps of at most `max_step` rad per joint, `options.limit_margin` inside
    the position limits (velocity limits do not apply to this offline solve). A local
    method: start it near the answer."""
    spec = kinematics.spec
    limits = JointLimits.of(spec)
    lower = limits.lower + options.limit_margin
    upper = limits.upper - options.limit_margin
    q_home = np.clip(np.asarray(spec.home, dtype=float), lower, upper)
    q = np.asarray(q0, dtype=float).copy()
    error = np.inf
    for iteration in range(1, max_iterations + 1):
        x, J = kinematics.fk_jacobian(q)
        delta = np.asarray(target, dtype=float) - x
        error = float(np.linalg.norm(delta))
        if error <= tolerance:
            return IKSolution(q, error, iteration - 1)
        step = clamped_step(J, gain * delta, q, q_home, lower, upper, options)
        q = q + scale_to_limits(step, np.full(spec.dof, max_step))
    return IKSolution(q, error, max_iterations)
