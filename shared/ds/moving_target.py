"""A learned system run towards a target that moves: the flow in the target's frame.

The model's attractor is x*; with the target at g(t) the motion follows
x_dot = f(x - g(t) + x*), so the whole flow moves with the target and keeps its shape
around it (the task encoded in the target's frame, as in the paper's Sec. V-G and
Fig. 23a). This is what the controller runs, one step at a time, and what the DMP
comparison integrates.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from shared.ds.model import StableDS
from shared.ds.rk4 import rk4_step_timed

GoalSchedule = Callable[[float], np.ndarray]  # time -> target position (d,)


def velocity_towards(
    model: StableDS, x: np.ndarray, target: np.ndarray, attractor: int = 0
) -> np.ndarray:
    """The model's velocity at x ((d,) or (n, d)) with its attractor moved to `target`."""
    return model.velocity(x + (model.attractors[attractor] - target))


def rollout_towards(
    model: StableDS,
    start: np.ndarray,
    goal: GoalSchedule,
    dt: float,
    steps: int,
    attractor: int = 0,
) -> np.ndarray:
    """Positions from `start` ((d,) or (n, d)) by RK4 while the target follows goal(t).

    Returns (steps + 1, d), or (steps + 1, n, d) for several starts.
    """
    x = np.array(start, dtype=float)
    if x.shape[-1] != model.dim:
        raise ValueError(f"start has dimension {x.shape[-1]}, the model {model.dim}")
    if dt <= 0 or steps < 0:
        raise ValueError(f"need dt > 0 and steps >= 0, got dt={dt}, steps={steps}")

    def field(t: float, y: np.ndarray) -> np.ndarray:
        return velocity_towards(model, y, goal(t), attractor)

    y = np.atleast_2d(x)
    path = np.empty((steps + 1, *y.shape))
    path[0] = y
    for k in range(steps):
        y = rk4_step_timed(field, k * dt, y, dt)
        path[k + 1] = y
    return path[:, 0] if x.ndim == 1 else path
