"""Synthetic data around the target (Sec. III-D1 of the paper).

Demonstrations approach the target from a few directions only, so EM has no reason to
give the attractor component a covariance whose regression matrix points inwards from
every side. Rotating the samples near the target about the target, positions and
velocities together, fills in the other directions while keeping the flow's shape.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import special_ortho_group


def random_rotations(dim: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """`count` orthogonal matrices (count, dim, dim) spreading the samples around the target.

    In 2-D the angles are evenly spaced (full coverage with few copies); in higher
    dimensions they are uniform on SO(d); in 1-D the only non-trivial one is the mirror.
    """
    if dim == 1:
        return -np.ones((count, 1, 1))
    if dim == 2:
        angles = 2 * np.pi * (np.arange(1, count + 1) / (count + 1)) + rng.uniform(0, 0.1)
        c, s = np.cos(angles), np.sin(angles)
        return np.stack([np.stack([c, -s], axis=1), np.stack([s, c], axis=1)], axis=1)
    rotations = special_ortho_group.rvs(dim, size=count, random_state=rng)
    return rotations.reshape(count, dim, dim)


def rotate_around_target(
    X: np.ndarray,
    V: np.ndarray,
    target: np.ndarray,
    radius: float,
    count: int,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Copies of the samples within `radius` of `target`, rotated about it `count` times.

    Returns (X_new, V_new), both (m, d); empty when no sample lies within the radius.
    """
    near = np.linalg.norm(X - target, axis=1) <= radius
    if count <= 0 or not near.any():
        return np.empty((0, X.shape[1])), np.empty((0, X.shape[1]))
    offsets, velocities = X[near] - target, V[near]
    rotations = random_rotations(X.shape[1], count, rng)
    X_new = target + np.einsum("cij,nj->cni", rotations, offsets).reshape(-1, X.shape[1])
    V_new = np.einsum("cij,nj->cni", rotations, velocities).reshape(-1, X.shape[1])
    return X_new, V_new
