"""How closely the reproductions from the demonstrations' starts follow the demonstrations.

Table III asks that C "include all training trajectories". A model whose flow from a
demonstration's start converges, but far from the demonstrated path, holds the start and
not the trajectory; this check makes the loop add components until the path is followed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy.spatial import cKDTree

from shared.ds.demos import Demonstration


def integrate_rk4(velocity: Callable, starts: np.ndarray, dt: float, steps: int) -> np.ndarray:
    """Fixed-step RK4 of all starts at once: positions (steps + 1, n, d)."""
    x = np.array(starts, dtype=float)
    path = np.empty((steps + 1, *x.shape))
    path[0] = x
    for i in range(steps):
        k1 = velocity(x)
        k2 = velocity(x + 0.5 * dt * k1)
        k3 = velocity(x + 0.5 * dt * k2)
        k4 = velocity(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        path[i + 1] = x
    return path


def path_deviation(velocity: Callable, demos: Sequence[Demonstration], scale: float) -> np.ndarray:
    """Per demonstration: mean distance of its samples to the reproduction from its start.

    Relative to `scale` (the data's extent). Time-free on purpose: a reproduction that is
    slower or faster than the demonstration but on its path is a good one.
    """
    duration = float(np.median([d.t[-1] - d.t[0] for d in demos]))
    steps = 600  # two demonstration durations at 300 steps each
    path = integrate_rk4(velocity, np.array([d.x[0] for d in demos]), duration / 300, steps)
    return np.array(
        [cKDTree(path[:, i]).query(demo.x)[0].mean() / scale for i, demo in enumerate(demos)]
    )
