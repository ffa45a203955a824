"""Classical fourth-order Runge-Kutta: the one step every integration in the project takes."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Field = Callable[[np.ndarray], np.ndarray]  # x_dot = f(x), rows of x are states
TimedField = Callable[[float, np.ndarray], np.ndarray]  # x_dot = f(t, x)


def rk4_step_timed(
    velocity: TimedField,
    t: float,
    x: np.ndarray,
    dt: float | np.ndarray,
    k1: np.ndarray | None = None,
) -> np.ndarray:
    """One step of x_dot = velocity(t, x) from time t: the field at t, t + dt/2 and t + dt.

    `dt` is a number or one step per row (shape (n, 1)); `k1`, when the caller already
    evaluated velocity(t, x), saves that evaluation.
    """
    half = t + 0.5 * dt
    k1 = velocity(t, x) if k1 is None else k1
    k2 = velocity(half, x + 0.5 * dt * k1)
    k3 = velocity(half, x + 0.5 * dt * k2)
    k4 = velocity(t + dt, x + dt * k3)
    return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def rk4_step(
    velocity: Field, x: np.ndarray, dt: float | np.ndarray, k1: np.ndarray | None = None
) -> np.ndarray:
    """One step of the autonomous x_dot = velocity(x); see rk4_step_timed."""
    return rk4_step_timed(lambda _t, y: velocity(y), 0.0, x, dt, k1)


def integrate_rk4(velocity: Field, starts: np.ndarray, dt: float, steps: int) -> np.ndarray:
    """Positions (steps + 1, n, d) from starts (n, d) under x_dot = velocity(x), fixed step."""
    x = np.array(starts, dtype=float)
    path = np.empty((steps + 1, *x.shape))
    path[0] = x
    for i in range(steps):
        x = rk4_step(velocity, x, dt)
        path[i + 1] = x
    return path
