"""2-D demonstrations that arc into a target, for the learning-core tests."""

from __future__ import annotations

import numpy as np

from shared.ds import Demonstration


def curve_demos(target, n=4, seed=0, sign=1.0) -> list[Demonstration]:
    """Arcs that end at rest at `target`, from starts spread around one side."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0, 120)
    demos = []
    for _ in range(n):
        start = target + np.array([sign * 4.0, 3.0]) + rng.normal(scale=0.3, size=2)
        s = 1 - (1 - t / t[-1]) ** 3  # eases into the target
        bend = np.sin(np.pi * s)[:, None] * np.array([0.0, 1.5 * sign])
        demos.append(Demonstration(t=t, x=(1 - s)[:, None] * start + s[:, None] * target + bend))
    return demos
