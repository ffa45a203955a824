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
from shared.ds.rk4 import integrate_rk4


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
