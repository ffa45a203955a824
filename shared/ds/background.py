"""A broad copy of each attractor component that takes over far from the data.

Far from the demonstrations GMR is ruled by whichever component is broadest, and its local
linear system was fitted along the data, so the flow there can point anywhere. The paper
(Sec. VI) suggests letting the attractor's own linear, stable dynamics drive the motion
outside the region of applicability. We do that inside the mixture itself: one more
Gaussian per attractor, centred on (x*, 0), with the attractor component's regression
matrix A, a covariance many times the data's extent and a tiny prior. Near the data its
weight is negligible; far away it is the broadest component and the flow becomes
A (x - x*), which converges. The result is still a plain GMM that any GMR code reads.
"""

from __future__ import annotations

import numpy as np


def background_component(
    A: np.ndarray, attractor: np.ndarray, extent: np.ndarray, scale: float
) -> tuple[np.ndarray, np.ndarray]:
    """Mean (2d,) and covariance (2d, 2d) of a Gaussian whose GMR read-out is A (x - x*)."""
    d = len(attractor)
    S = np.diag((scale * np.maximum(extent, 1e-3 * extent.max())) ** 2)
    cov = np.empty((2 * d, 2 * d))
    cov[:d, :d] = S
    cov[d:, :d] = A @ S  # so that S_vx S_xx^-1 = A
    cov[:d, d:] = cov[d:, :d].T
    velocity_var = A @ S @ A.T
    # A little conditional variance keeps the joint covariance positive definite.
    cov[d:, d:] = velocity_var + 1e-6 * np.trace(velocity_var) / d * np.eye(d)
    return np.concatenate([attractor, np.zeros(d)]), cov


def add_background(
    weights: np.ndarray,
    means: np.ndarray,
    covariances: np.ndarray,
    attractor_components: list[int],
    A: np.ndarray,
    extent: np.ndarray,
    prior: float,
    scale: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mixture with one background component per attractor appended (priors renormalised)."""
    extra_means, extra_covs = [], []
    for k in attractor_components:
        d = means.shape[1] // 2
        mean, cov = background_component(A[k], means[k, :d], extent, scale)
        extra_means.append(mean)
        extra_covs.append(cov)
    m = len(attractor_components)
    new_weights = np.concatenate([weights * (1 - prior * m), np.full(m, prior)])
    return new_weights, np.vstack([means, extra_means]), np.concatenate([covariances, extra_covs])
