"""The Cartesian field the loop executes, and its chord over one period.

The executed field is the policy's velocity plus the settling term of the last
centimetres, clamped to the Cartesian speed limit. At 50 Hz and 0.3 m/s the arm moves
6 mm a tick; one Euler step on the field at the tick's point cuts the field's bends, and
where neighbouring streamlines part (the edge of a demonstrated tube) the cut decides
which way the arm goes: a slowed arm, taking shorter steps, then goes elsewhere. The chord
of the executed field over the distance the arm will travel in one period follows the
streamline instead.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from shared.ds.rk4 import rk4_step

Field = Callable[[np.ndarray], np.ndarray]


def settle(
    V: np.ndarray, X: np.ndarray, goal: np.ndarray, radius: np.ndarray, gain: np.ndarray
) -> np.ndarray:
    """The velocities V (n, 3) at X, handed over to a position-error term in the last
    centimetres: (1 - w) V + w gain (goal - x), w rising smoothly from 0 at `radius` to 1
    at half of it; radius and gain are (n,), goal (n, 3).

    Near their goal the learned flows are least certain: they slow to a crawl where the
    demonstrations came to rest (0.05 mm/s 2 mm from the iCub's goal) or even point a
    little away from it, and a velocity-controlled arm comes to rest there, millimetres
    short. Alone (within half the radius) the position-error term brings the hand in
    exponentially at rate `gain`, at whatever speed the model had there.
    """
    error = goal - X
    distance = np.linalg.norm(error, axis=1)
    s = np.clip(2.0 * (radius - distance) / np.maximum(radius, 1e-12), 0.0, 1.0)
    w = (s * s * (3.0 - 2.0 * s))[:, None]
    return (1.0 - w) * V + w * gain[:, None] * error


def cap_speed(V: np.ndarray, cap: np.ndarray) -> np.ndarray:
    """Each row's velocity with its norm clamped to cap (n,), direction kept."""
    speed = np.linalg.norm(V, axis=1)
    return V * np.minimum(1.0, cap / np.maximum(speed, 1e-300))[:, None]


def chord(
    field: Field, X: np.ndarray, V: np.ndarray, horizon: np.ndarray, steps: int
) -> np.ndarray:
    """(phi(x, h) - x) / h for each row: the mean velocity along the field's streamline
    over each row's horizon h (n,), by `steps` RK4 steps; V is field(X), already known."""
    dt = (horizon / steps)[:, None]
    x = rk4_step(field, X, dt, k1=V)
    for _ in range(steps - 1):
        x = rk4_step(field, x, dt)
    return (x - X) / np.maximum(dt * steps, 1e-12)
