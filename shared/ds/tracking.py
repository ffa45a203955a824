"""How closely the reproductions from the demonstrations' starts follow the demonstrations.

Table III asks that C "include all training trajectories". A model whose flow from a
demonstration's start converges, but far from the demonstrated path, holds the start and
not the trajectory; this check makes the loop add components until the path is followed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from shared.ds.demos import Demonstration
from shared.ds.rk4 import integrate_rk4


@dataclass
class PathDeviation:
    """Per demonstration, relative to the data's extent, both ways between the demonstration
    and the reproduction from its start."""

    along: np.ndarray  # mean distance of the demonstration's samples to the reproduction
    detour: np.ndarray  # mean distance of the reproduction to the demonstration, per length


def path_deviation(
    velocity: Callable, demos: Sequence[Demonstration], scale: float
) -> PathDeviation:
    """How far the reproductions from the demonstrations' starts stray, relative to `scale`.

    Time-free on purpose: a reproduction that is slower or faster than the demonstration
    but on its path is a good one. `along` alone misses a detour: every demonstrated sample
    can lie near a reproduction that runs past a corner and comes back (LASA LShape at
    K = 3: 3 % along, 10 % detour), which `detour` measures.
    """
    duration = float(np.median([d.t[-1] - d.t[0] for d in demos]))
    steps = 600  # two demonstration durations at 300 steps each
    path = integrate_rk4(velocity, np.array([d.x[0] for d in demos]), duration / 300, steps)
    along = [cKDTree(path[:, i]).query(d.x)[0].mean() for i, d in enumerate(demos)]
    detour = [_detour(path[:, i], d.x) for i, d in enumerate(demos)]
    return PathDeviation(np.array(along) / scale, np.array(detour) / scale)


def _detour(path: np.ndarray, demo: np.ndarray) -> float:
    """Mean distance of a reproduction to the demonstration, weighted by the reproduction's
    arc length (the samples where it rests at the target weigh nothing)."""
    step = np.linalg.norm(np.diff(path, axis=0), axis=1)
    weight = np.concatenate([[0.0], step]) + np.concatenate([step, [0.0]])
    if not weight.sum() > 0:
        return 0.0
    return float(cKDTree(demo).query(path)[0] @ weight / weight.sum())
