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
    """J# of a Jacobian (m, n), or of each of stacked Jacobians (N, m, n), with damping that
    grows as the manipulability sqrt(det(J J^T)) falls."""
    Jt = J.mT
    JJt = J @ Jt
    w = np.sqrt(np.maximum(np.linalg.det(JJt), 0.0))
    ratio = w / options.manipulability_threshold
    if (ratio < 1.0).any():  # near a singularity (adding zero elsewhere costs a third)
        damping2 = (1.0 - np.minimum(ratio, 1.0)) ** 2 * options.damping_max**2
        JJt = JJt + damping2[..., None, None] * np.eye(J.shape[-2])
    # inv is LAPACK's gesv on the identity, as solve(A, I) is (the same bits), with a
    # third of solve's overhead per call, which is most of the cost for one robot.
    return Jt @ np.linalg.inv(JJt)


def scale_to_limits(q_dot: np.ndarray, velocity_limit: np.ndarray) -> np.ndarray:
    """Scale each whole vector (not each joint) so that |q_dot_i| <= limit_i, keeping its
    direction: q_dot is one robot's (n,) or one row per robot (N, n)."""
    ratio = (np.abs(q_dot) / velocity_limit).max(axis=-1, keepdims=True)
    return np.where(ratio > 1.0, q_dot / np.maximum(ratio, 1.0), q_dot)


def velocity_bounds(
    q: np.ndarray, limits: JointLimits, dt: float, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """The joint velocities (low, high) that keep each joint within its position limits
    (less the margin) for one period dt; never toward a limit already passed."""
    room_up = np.maximum(limits.upper - margin - q, 0.0) / dt
    room_down = np.maximum(q - (limits.lower + margin), 0.0) / dt
    return -room_down, room_up


def _solve_free(
    J: np.ndarray,
    v: np.ndarray,
    posture: np.ndarray,
    options: IKOptions,
    free: np.ndarray | None = None,
    held: np.ndarray | None = None,
) -> np.ndarray:
    """One pass of the clamping loop for N robots: the free joints realise what the held
    (clamped) joints leave of the task, plus the posture term in the null space; the held
    joints keep their values. `free` None: every joint is free (the first pass); `held`
    None: the clamped joints stop (they leave the whole task to the others)."""
    J_free = J if free is None else J * free[:, None, :]
    J_pinv = damped_pinv(J_free, options)
    # The null-space projector's columns of the held joints are zero (J_free's are), and
    # their rows are replaced by the held values below: no mask needed on it.
    null = np.eye(J.shape[-1]) - J_pinv @ J_free
    task = v if held is None else v - np.einsum("nij,nj->ni", J, held * ~free)
    wanted = np.einsum("nij,nj->ni", J_pinv, task) + np.einsum("nij,nj->ni", null, posture)
    if free is None:
        return wanted
    return np.where(free, wanted, 0.0 if held is None else held)


def clamping_loop(
    J: np.ndarray,
    v: np.ndarray,
    posture: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    options: IKOptions,
    *,
    hold: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """Damped least squares with Jacobian clamping (after Raunhardt and Boulic) for N
    robots: J (N, 3, n), v (N, 3), posture, low and high (N, n).

    A joint whose solution falls outside [low, high] is clamped and the other joints solve
    the task again, so the end effector keeps its direction as long as the free joints can
    produce it. A clamped joint keeps its clipped value (`hold`; its share of the task is
    subtracted) or stops (`hold=False`). Returns the last pass's solution and the same
    clipped to [low, high]. The loop runs on masks: each pass solves again only the robots
    that clamped a joint in the previous one (the others have reached their fixed point).
    """
    N, n = posture.shape
    wanted = _solve_free(J, v, posture, options)
    clipped = wanted.clip(low, high)
    free = clipped == wanted  # not `!=`: a NaN counts as clamped, as in later passes
    if free.all():  # the common case: no joint near a limit
        return wanted, clipped
    rows = np.nonzero(~free.all(axis=1))[0]  # robots whose loop goes on
    held = clipped if hold else None  # `hold`: what is clipped is held
    for _ in range(n - 1):
        # All rows as a slice: views, not copies (most of a pass's cost for one robot).
        at = slice(None) if rows.size == N else rows
        held_at = None if held is None else held[at]
        w = _solve_free(J[at], v[at], posture[at], options, free[at], held_at)
        c = w.clip(low[at], high[at])
        clamped = free[at] & (c != w)
        wanted[at], clipped[at] = w, c
        free[at] &= ~clamped
        rows = rows[clamped.any(axis=1)]
        if rows.size == 0:
            break
    return wanted, clipped


def ik_step_batch(
    J: np.ndarray,
    v: np.ndarray,
    q: np.ndarray,
    q_home: np.ndarray,
    limits: JointLimits,
    dt: float,
    options: IKOptions = IKOptions(),
) -> np.ndarray:
    """Joint velocities that realise the end-effector velocities `v` for one period `dt`,
    for N robots of one kind at once: J (N, 3, dof), v (N, 3), q and q_home (N, dof) or
    q_home (dof,) -> (N, dof).

    A joint that would pass a position limit within dt moves up to it and the others solve
    the task again (`clamping_loop`); then each robot's vector is scaled to its velocity
    limits.
    """
    J, v, q = np.asarray(J, dtype=float), np.asarray(v, dtype=float), np.asarray(q, dtype=float)
    posture = options.null_gain * (q_home - q)  # q_home (dof,) broadcasts over the rows
    low, high = velocity_bounds(q, limits, dt, options.limit_margin)
    _, q_dot = clamping_loop(J, v, posture, low, high, options, hold=True)
    return scale_to_limits(q_dot, limits.velocity)


def ik_step(
    J: np.ndarray,
    v: np.ndarray,
    q: np.ndarray,
    q_home: np.ndarray,
    limits: JointLimits,
    dt: float,
    options: IKOptions = IKOptions(),
) -> np.ndarray:
    """`ik_step_batch` of one robot: J (3, dof), v (3,), q and q_home (dof,) -> (dof,)."""
    J, v, q = (np.asarray(a, dtype=float)[None] for a in (J, v, q))
    return ik_step_batch(J, v, q, q_home, limits, dt, options)[0]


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
    """A position step that leaves out the joints it would push past a limit and solves
    again with the others (`clamping_loop` with the clamped joints stopped), so the task
    part of the step stays exact where clipping would distort it."""
    q = np.asarray(q, dtype=float)
    posture = options.null_gain * (q_home - q)
    step, _ = clamping_loop(
        J[None], v[None], posture[None], (lower - q)[None], (upper - q)[None], options, hold=False
    )
    return np.clip(q + step[0], np.minimum(lower, q), np.maximum(upper, q)) - q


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
