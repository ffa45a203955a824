"""Polishing the accepted fit: the same K, EM again with the synthetic data weighted down.

Table III's synthetic data (copies of the samples near the target, rotated about it) buy
the region check, but the demonstrations slow down near the target, so the copies are
most of the samples (LShape: 3072 of 5076) and pull the components there away from the
demonstrated flow: about 3-4 % of LASA test RMSE against plain GMR at the same K. Fitting
with lighter copies from the start makes more fits fail the region check, and the loop
settles on a smaller K, which costs more. So the loop runs as before; once a fit is
accepted, EM starts again from that mixture with each copy counting `weight` of a sample.
The loop keeps the result only if held-out demonstrations do not prefer the accepted
recipe (`held_out_errors`) and the result passes every check again (learn.py).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from shared.ds.demos import Demonstration, stack
from shared.ds.gmm import GaussianMixtureEM, table_iii_em
from shared.ds.gmr import GMRDynamics
from shared.ds.selection import held_out_folds

Mixture = tuple[np.ndarray, np.ndarray, np.ndarray]  # weights, means, covariances
# (joint samples, how many of them, at the end, are synthetic) of a set of demonstrations
FitData = Callable[[list[Demonstration], list[int]], tuple[np.ndarray, int]]


def polish_em(
    options, start: Mixture, fixed: np.ndarray, data: np.ndarray, n_synthetic: int, weight: float
) -> GaussianMixtureEM:
    """EM from `start` on `data`, whose last `n_synthetic` samples count `weight` each."""
    sample_weight = np.ones(len(data))
    sample_weight[len(data) - n_synthetic :] = weight
    em = table_iii_em(options, len(start[0]), fixed, random_state=0, init_mixture=start)
    return em.fit(data, sample_weight)


def held_out_errors(
    demos: Sequence[Demonstration],
    groups: Sequence[int],
    fit_data: FitData,
    options,
    start: Mixture,
    fixed: np.ndarray,
    weights: Sequence[float],
) -> list[float] | None:
    """Per weight of the copies, the held-out velocity error (as selection.py measures it)
    of EM from `start` on each fold's training demonstrations; None when nothing can be
    held out."""
    folds = held_out_folds(demos, groups, "demos")
    if not folds:
        return None
    axis_speed = np.sqrt(np.mean(stack(demos)[1] ** 2, axis=0))
    axis_speed = np.where(axis_speed > 0, axis_speed, 1.0)
    errors = np.zeros(len(weights))
    for train, train_groups, held in folds:
        data, n_synthetic = fit_data(train, train_groups)
        X, V = stack(held)
        for i, w in enumerate(weights):
            em = polish_em(options, start, fixed, data, n_synthetic, w)
            f = GMRDynamics(em.weights_, em.means_, em.covariances_).velocity
            errors[i] += np.sqrt(np.mean(((f(X) - V) / axis_speed) ** 2)) / len(folds)
    return errors.tolist()
