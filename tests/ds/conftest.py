"""Demonstration builders and fitted models shared by the learning-core tests."""

from __future__ import annotations

import numpy as np
import pytest

from shared.ds import Demonstration, StableDS, fit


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


@pytest.fixture(scope="session")
def curve_model() -> StableDS:
    """A model of `curve_demos` ending at the origin."""
    return fit(curve_demos(np.zeros(2)))
