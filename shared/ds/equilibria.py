"""Stable equilibria of the learned flow other than its attractors, found by Newton's method.

The region check integrates rollouts with steps of a few per cent of C's diagonal; a small
spurious basin between its rollouts goes unseen. LASA Multi_Models_3, seed 6, K = 15,
passed it with a stable equilibrium 15.5 mm from the target (Jacobian eigenvalues -57 and
-6.8) that the bench's reproduction from a training demonstration's 20th sample ran into.
Newton's method from the demonstrations' samples finds such roots of f directly.
"""

from __future__ import annotations

import numpy as np

from shared.ds.gmr import GMRDynamics

MAX_STARTS = 400  # Newton from this many demonstration samples at most
ITERATIONS = 40


def spurious_attractors(
    dynamics: GMRDynamics,
    starts: np.ndarray,
    attractors: np.ndarray,
    tolerance: float,
    speed_scale: float,
) -> np.ndarray:
    """Stable roots of f (every Jacobian eigenvalue's real part negative) reached by
    Newton's method from `starts`, farther than `tolerance` from every attractor; (n, d).

    A root is where |f| is below 1e-6 of `speed_scale`. Steps are capped at `tolerance`
    times ten so that an iterate does not jump across the data.
    """
    if len(starts) > MAX_STARTS:
        # A fixed draw of its own: the fits after the check keep their random streams.
        starts = starts[np.random.default_rng(17).choice(len(starts), MAX_STARTS, replace=False)]
    x = np.array(starts, dtype=float)
    cap = 10.0 * tolerance
    for _ in range(ITERATIONS):
        step = np.einsum("nij,nj->ni", np.linalg.pinv(dynamics.jacobian(x)), dynamics.velocity(x))
        length = np.linalg.norm(step, axis=1, keepdims=True)
        x -= step * np.minimum(1.0, cap / np.maximum(length, 1e-300))
    still = np.linalg.norm(dynamics.velocity(x), axis=1) < 1e-6 * speed_scale
    away = np.linalg.norm(x[:, None] - attractors[None], axis=2).min(axis=1) > tolerance
    found = x[still & away]
    if not len(found):
        return found
    stable = np.all(np.linalg.eigvals(dynamics.jacobian(found)).real < 0, axis=1)
    return _distinct(found[stable], tolerance)


def _distinct(points: np.ndarray, distance: float) -> np.ndarray:
    """One representative of each group of points closer than `distance`."""
    kept: list[np.ndarray] = []
    for p in points:
        if all(np.linalg.norm(p - q) > distance for q in kept):
            kept.append(p)
    return np.array(kept).reshape(-1, points.shape[1])
