"""Human-like demonstration paths: a smooth curve through via points, timed by a
minimum-jerk profile, with a small smooth deviation and sensor-like noise.

A person moving through a few via points keeps going through them (no stop at each), and
their speed along the path rises and falls in a bell shape, zero at both ends (Flash and
Hogan's minimum jerk). So the curve is a natural cubic spline through the via points
over their chord length (its speed is continuous: no stop at a via point, which a
shape-preserving PCHIP makes wherever every coordinate is flat or turns), and the path
parameter follows the minimum-jerk polynomial in time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from shared.motion.profiles import min_jerk, smooth_noise


@dataclass(frozen=True)
class PathNoise:
    deviation: float = 0.004  # m, scale of the smooth deviation (zero at both ends)
    sample: float = 0.0002  # m, white noise per sample (none at the ends)


def via_point_curve(points: np.ndarray) -> CubicSpline:
    """Curve c(u), u in [0, 1] by chord length, through every via point in order."""
    points = np.asarray(points, dtype=float)
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if np.any(chords <= 0):
        raise ValueError("via points must be distinct one after the next")
    u = np.concatenate([[0.0], np.cumsum(chords)]) / chords.sum()
    return CubicSpline(u, points, axis=0, bc_type="natural")


def demonstration_path(
    points: np.ndarray,
    duration: float,
    dt: float,
    rng: np.random.Generator,
    noise: PathNoise = PathNoise(),
) -> tuple[np.ndarray, np.ndarray]:
    """Times (n,) and positions (n, 3) of one demonstration through `points`, ending
    exactly at the last point, at rest."""
    t = np.arange(0.0, duration + 1e-9, dt)
    t[-1] = duration
    s = min_jerk(t / duration)
    x = via_point_curve(points)(s)
    x += smooth_noise(rng, s, noise.deviation)
    x[1:-1] += rng.normal(scale=noise.sample, size=(len(t) - 2, x.shape[1]))
    x[0], x[-1] = points[0], points[-1]
    return t, x
