"""Smooth motion profiles: the minimum-jerk ramp and a smooth random deviation, used by the
demonstration generators (robots, teach, eval) and the moving targets of the benches."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def min_jerk(r: np.ndarray) -> np.ndarray:
    """The minimum-jerk profile 10 r^3 - 15 r^4 + 6 r^5: 0 to 1 at rest at both ends."""
    return 10 * r**3 - 15 * r**4 + 6 * r**5


def min_jerk_move(
    g0: np.ndarray, g1: np.ndarray, t0: float, duration: float
) -> Callable[[float], np.ndarray]:
    """A target that moves smoothly from g0 to g1 over [t0, t0 + duration] (as a tracked
    ball moves): a function of time."""
    g0, g1 = np.asarray(g0, float), np.asarray(g1, float)

    def goal(t: float) -> np.ndarray:
        r = np.clip((t - t0) / duration, 0.0, 1.0)
        return g0 + min_jerk(r) * (g1 - g0)

    return goal


def smooth_noise(rng: np.random.Generator, p: np.ndarray, scale: float) -> np.ndarray:
    """A smooth random deviation, zero at both ends: a few sine modes in the path parameter."""
    modes = np.arange(1, 4)
    coef = rng.normal(scale=scale / modes[:, None], size=(3, 3))  # (mode, dim)
    return np.sin(np.pi * p[:, None] * modes[None, :]) @ coef
