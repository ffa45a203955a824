"""Fixed-step fourth-order Runge-Kutta for autonomous fields, all starts at once."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def integrate_rk4(velocity: Callable, starts: np.ndarray, dt: float, steps: int) -> np.ndarray:
    """Positions (steps + 1, n, d) from starts (n, d) under x_dot = velocity(x)."""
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
