"""Choosing how many components the data supports: held-out demonstrations.

Table III stops at the first K that is stable with a verified region, which is often too
coarse to follow the motion; the training error alone always asks for more components and
overfits (a thin component extrapolates wildly). A demonstration the mixture has not seen
tells the two apart: the K the loop aims for is the smallest whose velocity error on
held-out demonstrations is within a few per cent of the best.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from shared.ds.demos import Demonstration, stack
from shared.ds.gmm import GaussianMixtureEM
from shared.ds.gmr import GMRDynamics

MAX_FOLDS = 2
MAX_SAMPLES = 400  # EM on a subsample: the choice of K needs the shape, not every sample
PATIENCE = 3  # Ks past the best without a better held-out error before the scan stops


def held_out_k(
    demos: Sequence[Demonstration],
    groups: Sequence[int],
    k_range: range,
    fit_data: Callable[[list[int]], np.ndarray],  # training samples of these demonstrations
    fixed: np.ndarray,
    options,
    rng: np.random.Generator,
    slack: float = 0.05,
) -> tuple[int | None, dict[int, float]]:
    """The K to aim for, and the held-out error (RMS, / median speed) of every K tried.

    Returns (None, {}) when no demonstration can be held out (each attractor's group
    needs another demonstration left to train on).
    """
    counts = np.bincount(groups)
    candidates = [i for i, g in enumerate(groups) if counts[g] >= 2]
    if not candidates:
        return None, {}
    folds = [candidates[j] for j in np.linspace(0, len(candidates) - 1, MAX_FOLDS).astype(int)]
    folds = sorted(set(folds))
    errors: dict[int, float] = {}
    for k in k_range:
        fold_errors = []
        for held in folds:
            data = fit_data([i for i in range(len(demos)) if i != held])
            if len(data) > MAX_SAMPLES:
                data = data[rng.choice(len(data), MAX_SAMPLES, replace=False)]
            em = GaussianMixtureEM(
                k,
                fixed,
                options.reg_covar,
                options.tol,
                options.max_iter,
                1,
                int(rng.integers(2**31 - 1)),
            ).fit(data)
            f = GMRDynamics(em.weights_, em.means_, em.covariances_).velocity
            X, V = stack([demos[held]])
            fold_errors.append(np.sqrt(np.mean((f(X) - V) ** 2)))
        errors[k] = float(np.mean(fold_errors))
        best_k = min(errors, key=errors.get)
        if k - best_k >= PATIENCE:
            break
    speed = float(np.median(np.linalg.norm(stack(demos)[1], axis=1)))
    errors = {k: e / speed for k, e in errors.items()}
    best = min(errors.values())
    return min(k for k, e in errors.items() if e <= (1 + slack) * best), errors
