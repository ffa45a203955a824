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


# The paper's Table IV, theoretical systems (clean and noisy columns).
PAPER_TABLE_IV: dict[str, dict] = {
    "system1": {
        "dim": 2,
        "n_demos": 6,
        "K": 7,
        "metrics": {"MPP": 0.08, "APP": 0.006, "CPP": 4.24, "MPV": 0.69, "APV": 0.003, "CPV": 3.43},
        "noisy": {"MPP": 0.60, "APP": 0.08, "CPP": 12.01, "MPV": 1.10, "APV": 0.019, "CPV": 7.11},
    },
    "system2": {
        "dim": 2,
        "n_demos": 6,
        "K": 2,
        "metrics": {"MPP": 0.01, "APP": 0.008, "CPP": 5.93, "MPV": 0.02, "APV": 0.001, "CPV": 1.02},
        "noisy": {"MPP": 0.09, "APP": 0.03, "CPP": 14.50, "MPV": 0.08, "APV": 0.003, "CPV": 2.02},
    },
    "system3": {
        "dim": 2,
        "n_demos": 6,
        "K": 6,
        "metrics": {"MPP": 0.03, "APP": 0.007, "CPP": 5.33, "MPV": 0.17, "APV": 0.008, "CPV": 5.85},
        "noisy": {"MPP": 0.11, "APP": 0.03, "CPP": 14.21, "MPV": 0.22, "APV": 0.01, "CPV": 12.01},
    },
    "system4": {
        "dim": 2,
        "n_demos": 6,
        "K": 13,
        "metrics": {"MPP": 0.01, "APP": 0.004, "CPP": 2.05, "MPV": 0.06, "APV": 0.003, "CPV": 2.41},
        "noisy": {"MPP": 0.22, "APP": 0.01, "CPP": 11.2, "MPV": 0.21, "APV": 0.007, "CPV": 5.41},
    },
    "system5": {
        "dim": 3,
        "n_demos": 10,
        "K": 12,
        "metrics": {"MPP": 0.07, "APP": 0.01, "CPP": 6.12, "MPV": 0.21, "APV": 0.006, "CPV": 6.51},
        "noisy": {"MPP": 0.12, "APP": 0.10, "CPP": 16.53, "MPV": 0.31, "APV": 0.013, "CPV": 18.04},
    },
}

# The paper's Table IV, robot rows (printed in the noise columns; 3-D end-effector
# positions, R = the number of demonstrations). The table states no unit.
PAPER_TABLE_IV_ROBOTS: dict[str, dict] = {
    "katana_brick": {
        "dim": 3,
        "n_demos": 4,
        "K": 4,
        "metrics": {"MPP": 0.34, "APP": 0.21, "CPP": 20.08, "MPV": 0.17, "APV": 0.10, "CPV": 13.52},
    },
    "hoap3_box": {
        "dim": 3,
        "n_demos": 4,
        "K": 5,
        "metrics": {"MPP": 0.42, "APP": 0.33, "CPP": 26.02, "MPV": 0.21, "APV": 0.18, "CPV": 15.60},
    },
}
