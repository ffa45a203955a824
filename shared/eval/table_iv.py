"""The six accuracy metrics of the paper's Table IV (notes [2]-[7]), exactly as printed.

Reading of the notes (our interpretation, where they leave room):
- R trajectories j = 1..R; each pairs a reproduction xi_hat (the learned system) with the
  theoretical trajectory xi from the same start, sampled at the same times (time-aligned).
- i runs over every datapoint of every trajectory, M is their total number (sum of M_j).
  This is the reading under which the table is self-consistent: CPP / APP = M / R, the mean
  number of points per trajectory, is 500-760 in the paper's clean rows, i.e. trajectories of
  several hundred samples; under the other reading (M per trajectory) it would be 35 points.
- Delta xi_j is the path length of the j-th theoretical trajectory, sum_i ||xi^{i+1} - xi^i||;
  Delta xi_dot_j is the path length of its velocity profile, sum_i ||xi_dot^{i+1} - xi_dot^i||.
- APP, CPP, APV and CPV use the squared norm, as printed (so they carry a unit of length, not
  the "fraction of the length" the prose suggests); MPP and MPV use the norm.

    MPP = R max_i ||xi_hat^i - xi^i|| / sum_j Delta xi_j
    APP = R sum_i ||xi_hat^i - xi^i||^2 / (M sum_j Delta xi_j)
    CPP = sum_i ||xi_hat^i - xi^i||^2 / sum_j Delta xi_j
and MPV, APV, CPV the same on velocities.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from shared.eval.trajectory_metrics import path_length

METRIC_NAMES = ("MPP", "APP", "CPP", "MPV", "APV", "CPV")


def _triple(learned: Sequence[np.ndarray], true: Sequence[np.ndarray]) -> tuple[float, ...]:
    if len(learned) != len(true) or len(true) == 0:
        raise ValueError(f"{len(learned)} learned trajectories for {len(true)} theoretical ones")
    R = len(true)
    errors = []
    for j, (a, b) in enumerate(zip(learned, true, strict=True)):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        if a.shape != b.shape:
            raise ValueError(f"trajectory {j}: learned {a.shape} vs theoretical {b.shape}")
        if a.ndim == 1:
            a, b = a[:, None], b[:, None]
        errors.append(np.linalg.norm(a - b, axis=1))
    e = np.concatenate(errors)
    M = e.shape[0]
    total_length = sum(path_length(b) for b in true)
    if total_length <= 0:
        raise ValueError("the theoretical trajectories have zero total length")
    maximum = R * float(np.max(e)) / total_length
    cumulative = float(np.sum(e**2)) / total_length
    average = R * cumulative / M
    return maximum, average, cumulative


def table_iv_metrics(
    learned_x: Sequence[np.ndarray],
    true_x: Sequence[np.ndarray],
    learned_v: Sequence[np.ndarray],
    true_v: Sequence[np.ndarray],
) -> dict[str, float]:
    """MPP, APP, CPP (positions) and MPV, APV, CPV (velocities) over R paired trajectories.

    Each argument is a sequence of R arrays (M_j, d); pair j must have the same shape in the
    learned and theoretical lists.
    """
    mpp, app, cpp = _triple(learned_x, true_x)
    mpv, apv, cpv = _triple(learned_v, true_v)
    return {"MPP": mpp, "APP": app, "CPP": cpp, "MPV": mpv, "APV": apv, "CPV": cpv}


def score(model, system, n_tests: int, seed: int) -> tuple[dict[str, float], list[tuple]]:
    """Table IV metrics of a model of `system` over n_tests uniform random starts in its
    region, each against the true trajectory from the same start at the same times.

    Also returns the pairs (t, X, V, X_learned, V_learned), one per test trajectory.
    """
    starts = system.random_starts(n_tests, np.random.default_rng([seed, 7]))
    true = system.trajectories(starts)
    pairs = []
    with np.errstate(all="ignore"):
        for t, X, V in true:
            P = model.rollout(X[0], system.dt, len(t) - 1)
            pairs.append((t, X, V, P, model.velocity(P)))
    metrics = table_iv_metrics(
        [p[3] for p in pairs], [p[1] for p in pairs], [p[4] for p in pairs], [p[2] for p in pairs]
    )
    return metrics, pairs


def _paper_row(dim: int, n_demos: int, K: int, metrics: tuple, noisy: tuple | None = None) -> dict:
    """One printed row of Table IV; `metrics` and `noisy` in METRIC_NAMES order."""
    row = {
        "dim": dim,
        "n_demos": n_demos,
        "K": K,
        "metrics": dict(zip(METRIC_NAMES, metrics, strict=True)),
    }
    if noisy is not None:
        row["noisy"] = dict(zip(METRIC_NAMES, noisy, strict=True))
    return row


# The paper's Table IV, theoretical systems (clean and noisy columns):
# _paper_row(dim, demonstrations, K, (MPP, APP, CPP, MPV, APV, CPV), noisy=(...)).
# fmt: off
PAPER_TABLE_IV: dict[str, dict] = {
    "system1": _paper_row(2, 6, 7, (0.08, 0.006, 4.24, 0.69, 0.003, 3.43),
                          noisy=(0.60, 0.08, 12.01, 1.10, 0.019, 7.11)),
    "system2": _paper_row(2, 6, 2, (0.01, 0.008, 5.93, 0.02, 0.001, 1.02),
                          noisy=(0.09, 0.03, 14.50, 0.08, 0.003, 2.02)),
    "system3": _paper_row(2, 6, 6, (0.03, 0.007, 5.33, 0.17, 0.008, 5.85),
                          noisy=(0.11, 0.03, 14.21, 0.22, 0.01, 12.01)),
    "system4": _paper_row(2, 6, 13, (0.01, 0.004, 2.05, 0.06, 0.003, 2.41),
                          noisy=(0.22, 0.01, 11.2, 0.21, 0.007, 5.41)),
    "system5": _paper_row(3, 10, 12, (0.07, 0.01, 6.12, 0.21, 0.006, 6.51),
                          noisy=(0.12, 0.10, 16.53, 0.31, 0.013, 18.04)),
}
# fmt: on

# The paper's Table IV, robot rows (printed in the noise columns; 3-D end-effector
# positions, R = the number of demonstrations). The table states no unit.
PAPER_TABLE_IV_ROBOTS: dict[str, dict] = {
    "katana_brick": _paper_row(3, 4, 4, (0.34, 0.21, 20.08, 0.17, 0.10, 13.52)),
    "hoap3_box": _paper_row(3, 4, 5, (0.42, 0.33, 26.02, 0.21, 0.18, 15.60)),
}
