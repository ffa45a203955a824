"""Is a Cartesian path within an arm's reach? Position IK along it, warm-started sample by
sample, must come within a tolerance everywhere; the joint path is the by-product.

The solve is local, so a path is tried from several first postures (the given one, then
seeded random ones within the limits); a joint-limit dead end on one branch of the arm
is not "out of reach" if another branch follows the whole path. Only when every try
fails is the path refused, at the sample where the try that got furthest stopped.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from shared.robots.ik import IKOptions, solve_position
from shared.robots.kinematics import Kinematics

REACH_TOLERANCE_M = 1e-3
FOLLOW_OPTIONS = IKOptions(null_gain=0.0, limit_margin=0.06)


class UnreachableError(ValueError):
    """A path sample the arm cannot reach; names the demonstration, the sample, how far."""


@dataclass(frozen=True)
class _Stop:
    index: int
    error: float


def _follow(
    kinematics: Kinematics, x: np.ndarray, q: np.ndarray, tolerance: float
) -> np.ndarray | _Stop:
    Q = np.empty((len(x), kinematics.dof))
    for i, target in enumerate(x):
        # No pull toward home: each start keeps its own branch, and from one sample to
        # the next the joints make the least motion that follows the path.
        solution = solve_position(
            kinematics,
            target,
            q,
            tolerance=tolerance / 10,
            max_iterations=300 if i == 0 else 100,
            options=FOLLOW_OPTIONS,
        )
        if solution.error > tolerance:
            return _Stop(i, solution.error)
        q = Q[i] = solution.q
    return Q


def joint_path(
    kinematics: Kinematics,
    x: np.ndarray,
    q0: np.ndarray | None = None,
    *,
    tolerance: float = REACH_TOLERANCE_M,
    label: object = None,
    t: np.ndarray | None = None,
    restarts: int = 30,
    seed: int = 0,
) -> np.ndarray:
    """Joint positions (n, dof) that put the end effector on each of `x` (n, 3) within
    `tolerance`, or `UnreachableError` naming the sample and the distance."""
    spec = kinematics.spec
    x = np.asarray(x, dtype=float)
    lower = np.array([j.lower for j in spec.joints])
    upper = np.array([j.upper for j in spec.joints])
    rng = np.random.default_rng(seed)
    first = np.asarray(spec.home if q0 is None else q0, dtype=float)
    furthest = _Stop(-1, np.inf)
    for start in [first, *rng.uniform(lower, upper, size=(restarts, spec.dof))]:
        result = _follow(kinematics, x, start, tolerance)
        if isinstance(result, np.ndarray):
            return result
        if (result.index, -result.error) > (furthest.index, -furthest.error):
            furthest = result
    i, target = furthest.index, x[furthest.index]
    where = f"demonstration {label}, " if label is not None else ""
    when = f" (t = {t[i]:.2f} s)" if t is not None else ""
    raise UnreachableError(
        f"{spec.name}: {where}sample {i}{when} at ({target[0]:.3f}, {target[1]:.3f}, "
        f"{target[2]:.3f}) is out of reach: the closest the arm gets is "
        f"{furthest.error * 1000:.1f} mm away"
    )


def check_reachable(
    kinematics: Kinematics,
    paths: Sequence[tuple[object, np.ndarray, np.ndarray]],
    tolerance: float = REACH_TOLERANCE_M,
) -> list[np.ndarray]:
    """`paths` of (label, t, x): the joint path of each, each tried from home first."""
    return [
        joint_path(kinematics, x, tolerance=tolerance, label=label, t=t) for label, t, x in paths
    ]


def joint_speeds(Q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Largest |dq/dt| of each joint along a joint path (finite differences)."""
    return np.max(np.abs(np.diff(Q, axis=0)) / np.diff(t)[:, None], axis=0)
