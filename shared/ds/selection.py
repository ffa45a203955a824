"""Choosing how many components the data supports: held-out demonstrations.

Table III stops at the first K that is stable with a verified region, which is often too
coarse to follow the motion; the training error alone always asks for more components and
overfits (a thin component extrapolates wildly). A demonstration the mixture has not seen
tells the two apart: the K the loop aims for is the smallest whose velocity error on
held-out demonstrations is within a few per cent of the best.

The error is measured per axis in that axis's demonstrated speed (RMS), so that an axis
in large units does not decide K alone: System 2 of Table IV ([0, 360] x [-2, 2]) chose
K = 5 on its first axis's error, and K = 2 (the paper's) per axis.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from shared.ds.demos import Demonstration, stack
from shared.ds.gmm import table_iii_em
from shared.ds.gmr import GMRDynamics

MAX_FOLDS = 3
MAX_SAMPLES = 300  # EM on a subsample: the choice of K needs the shape, not every sample
PATIENCE = 3  # Ks past the best without a better held-out error before the scan stops


def held_out_k(
    demos: Sequence[Demonstration],
    groups: Sequence[int],
    k_range: range,
    fit_data: Callable[[list[Demonstration], list[int]], np.ndarray],
    fixed: np.ndarray,
    options,
    rng: np.random.Generator,
    slack: float = 0.12,
) -> tuple[int | None, dict[int, float]]:
    """The K to aim for, and the held-out error of every K tried (RMS over the axes, each in
    the RMS of that axis's demonstrated velocity).

    `fit_data(demos, groups)` gives the joint training samples of a set of demonstrations.
    Returns (None, {}) when nothing can be held out.
    """
    folds = _folds(demos, groups, options.k_selection)
    if not folds:
        return None, {}
    axis_speed = np.sqrt(np.mean(stack(demos)[1] ** 2, axis=0))
    axis_speed = np.where(axis_speed > 0, axis_speed, 1.0)  # an axis that never moves
    errors: dict[int, float] = {}
    for k in k_range:
        fold_errors = []
        for train, train_groups, held in folds:
            data = fit_data(train, train_groups)
            if len(data) > MAX_SAMPLES:
                data = data[rng.choice(len(data), MAX_SAMPLES, replace=False)]
            seed = int(rng.integers(2**31 - 1))
            em = table_iii_em(options, k, fixed, seed, n_init=1).fit(data)
            f = GMRDynamics(em.weights_, em.means_, em.covariances_).velocity
            X, V = stack(held)
            fold_errors.append(np.sqrt(np.mean(((f(X) - V) / axis_speed) ** 2)))
        errors[k] = float(np.mean(fold_errors))
        best_k = min(errors, key=errors.get)
        if k - best_k >= PATIENCE:
            break
    best = min(errors.values())
    return min(k for k, e in errors.items() if e <= (1 + slack) * best), errors


def _folds(demos, groups, mode: str) -> list[tuple[list, list[int], list]]:
    """(training demos, their groups, held-out demos) per fold.

    "demos": whole demonstrations are held out (one per fold; each attractor keeps at
    least one). "segments": a contiguous stretch of every demonstration is held out, so
    the test is on the demonstrated motion itself and still not on samples next to
    training ones.
    """
    if mode == "demos":
        return _demo_folds(demos, groups)
    if mode == "segments":
        return _segment_folds(demos, groups)
    raise ValueError(f"k_selection must be 'demos' or 'segments', not {mode!r}")


def _demo_folds(demos, groups) -> list[tuple[list, list[int], list]]:
    counts = np.bincount(groups)
    candidates = [i for i, g in enumerate(groups) if counts[g] >= 2]
    if not candidates:
        return []
    picks = np.linspace(0, len(candidates) - 1, MAX_FOLDS).astype(int)
    return [
        (
            [d for i, d in enumerate(demos) if i != held],
            [g for i, g in enumerate(groups) if i != held],
            [demos[held]],
        )
        for held in sorted({candidates[j] for j in picks})
    ]


def _segment_folds(demos, groups) -> list[tuple[list, list[int], list]]:
    folds = []
    for fold in range(MAX_FOLDS):
        lo, hi = 0.15 + 0.4 * fold, 0.35 + 0.4 * fold  # shares of each demonstration
        train, train_groups, held = [], [], []
        for demo, group in zip(demos, groups, strict=True):
            n = len(demo.t)
            a, b = int(lo * n), max(int(hi * n), int(lo * n) + 1)
            for part in (slice(0, a), slice(b, n)):
                if part.stop - part.start >= 2:
                    train.append(_piece(demo, part))
                    train_groups.append(group)
            held.append(_piece(demo, slice(a, b)))
        folds.append((train, train_groups, held))
    return folds


def _piece(demo: Demonstration, part: slice) -> Demonstration:
    return Demonstration(t=demo.t[part], x=demo.x[part], v=demo.velocities[part])
