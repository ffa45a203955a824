"""Trajectory and velocity-field metrics for the LASA and DMP benchmarks (vectorised numpy).

LASA protocol (DESIGN, the ds-opt evaluation scripts):
- `rmse`: per point sqrt(mean over dimensions of (f(x) - x_dot)^2), averaged over points;
- `e_dot`: per point |1 - cos(angle(f(x), x_dot))|, averaged over points;
- `dtw_distance`: the unnormalised sum of Euclidean distances along the DTW path, with a
  Sakoe-Chiba window of 20 samples widened to the length difference (as ds-opt's `dtw.m`);
- `swept_error_area`: sum of the quadrilateral areas between time-aligned samples.

For the DMP comparison (Sec. V-G): Hausdorff distance, overshoot past the goal, curvature,
RMS jerk, time to target, final error, deviation of the approach direction near the target.
All trajectories are arrays of shape (n, d).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import directed_hausdorff

_EPS = 1e-12


def _traj(X: np.ndarray) -> np.ndarray:
    X = np.asarray(X, dtype=float)
    if X.ndim == 1:
        X = X[:, None]
    if X.ndim != 2:
        raise ValueError(f"a trajectory must be (n, d); got shape {X.shape}")
    return X


# ---------------------------------------------------------------- velocity-field accuracy
def rmse(V_pred: np.ndarray, V_true: np.ndarray) -> float:
    """Mean over points of sqrt(mean over dimensions of the squared velocity error)."""
    V_pred, V_true = _traj(V_pred), _traj(V_true)
    return float(np.mean(np.sqrt(np.mean((V_pred - V_true) ** 2, axis=1))))


def e_dot(V_pred: np.ndarray, V_true: np.ndarray) -> float:
    """Mean over points of |1 - cos(angle between predicted and true velocity)|."""
    V_pred, V_true = _traj(V_pred), _traj(V_true)
    norms = np.linalg.norm(V_pred, axis=1) * np.linalg.norm(V_true, axis=1)
    cos = np.einsum("ij,ij->i", V_pred, V_true) / np.maximum(norms, _EPS)
    return float(np.mean(np.abs(1.0 - cos)))


# ---------------------------------------------------------------- trajectory distances
def dtw_distance(A: np.ndarray, B: np.ndarray, window: int | None = 20) -> float:
    """Unnormalised DTW distance: sum of Euclidean distances along the optimal warping path.

    The window (Sakoe-Chiba band, in samples) is widened to |len(A) - len(B)| as in ds-opt's
    `dtw.m`; None means no window. Each row of the cost table is solved at once: within a row
    D[j] = min(a_j, c_j + D[j-1]) is D = P + cummin(a - P) with P the prefix sum of c.
    """
    A, B = _traj(A), _traj(B)
    if A.shape[1] != B.shape[1]:
        raise ValueError(f"dimensions differ: {A.shape[1]} and {B.shape[1]}")
    if len(A) == 0 or len(B) == 0:
        raise ValueError("DTW of an empty trajectory")
    if len(A) > len(B):  # iterate over the shorter one; DTW is symmetric
        A, B = B, A
    n, m = len(A), len(B)
    w = max(n, m) if window is None else max(int(window), m - n)
    prev = np.full(m + 1, np.inf)
    prev[0] = 0.0
    for i in range(n):
        lo, hi = max(0, i - w), min(m - 1, i + w)
        c = np.sqrt(np.sum((B[lo : hi + 1] - A[i]) ** 2, axis=1))
        a = c + np.minimum(prev[lo : hi + 1], prev[lo + 1 : hi + 2])
        P = np.cumsum(c)
        cur = np.full(m + 1, np.inf)
        cur[lo + 1 : hi + 2] = P + np.minimum.accumulate(a - P)
        prev = cur
    return float(prev[m])


def _pad_to(X: np.ndarray, n: int) -> np.ndarray:
    if len(X) >= n:
        return X[:n]
    return np.concatenate([X, np.repeat(X[-1:], n - len(X), axis=0)])


def _triangle_areas(P: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    u, v = Q - P, R - P
    uu = np.einsum("ij,ij->i", u, u)
    vv = np.einsum("ij,ij->i", v, v)
    uv = np.einsum("ij,ij->i", u, v)
    return 0.5 * np.sqrt(np.maximum(uu * vv - uv**2, 0.0))


def swept_error_area(A: np.ndarray, B: np.ndarray) -> float:
    """Sum of the areas of the quadrilaterals (A_k, A_k+1, B_k+1, B_k) between time-aligned
    samples; the shorter trajectory is held at its last point. Each quadrilateral is split
    into two triangles, which works in any dimension."""
    A, B = _traj(A), _traj(B)
    n = max(len(A), len(B))
    A, B = _pad_to(A, n), _pad_to(B, n)
    a0, a1, b0, b1 = A[:-1], A[1:], B[:-1], B[1:]
    return float(np.sum(_triangle_areas(a0, a1, b1) + _triangle_areas(a0, b1, b0)))


def hausdorff_distance(A: np.ndarray, B: np.ndarray) -> float:
    """Symmetric Hausdorff distance between two point sets (trajectories as paths)."""
    A, B = _traj(A), _traj(B)
    return float(max(directed_hausdorff(A, B)[0], directed_hausdorff(B, A)[0]))


# ---------------------------------------------------------------- goal reaching
def final_error(X: np.ndarray, goal: np.ndarray) -> float:
    """Distance from the last sample to the goal."""
    return float(np.linalg.norm(_traj(X)[-1] - np.asarray(goal, dtype=float)))


def converged(X: np.ndarray, goal: np.ndarray, tol: float) -> bool:
    """Whether the trajectory ends within tol of the goal."""
    return final_error(X, goal) < tol


def cut_at_arrival(X: np.ndarray, goal: np.ndarray, tol: float) -> np.ndarray:
    """The trajectory up to the first sample within tol of the goal (all of it if never)."""
    close = np.nonzero(np.linalg.norm(X - goal, axis=1) < tol)[0]
    return X[: close[0] + 1] if len(close) else X


def time_to_target(X: np.ndarray, goal: np.ndarray, dt: float, tol: float) -> float:
    """First time after which the trajectory stays within tol of the goal (inf if never)."""
    dist = np.linalg.norm(_traj(X) - np.asarray(goal, dtype=float), axis=1)
    outside = np.nonzero(dist >= tol)[0]
    if len(outside) == 0:
        return 0.0
    if outside[-1] == len(dist) - 1:
        return float("inf")
    return float((outside[-1] + 1) * dt)


def overshoot(
    X: np.ndarray,
    goal: np.ndarray,
    direction: np.ndarray | None = None,
    radius: float | None = None,
) -> float:
    """How far the trajectory goes past the goal along the approach direction.

    The direction defaults to the straight line from the first sample to the goal; the
    overshoot is max(0, max_k (x_k - g) . u). With `radius`, only the samples from the first
    entry into the ball of that radius around the goal count (so that a curved path whose
    start lies "beyond" the goal along u is not read as an overshoot).
    """
    X = _traj(X)
    goal = np.asarray(goal, dtype=float)
    u = goal - X[0] if direction is None else np.asarray(direction, dtype=float)
    u = u / max(float(np.linalg.norm(u)), _EPS)
    if radius is not None:
        inside = np.nonzero(np.linalg.norm(X - goal, axis=1) < radius)[0]
        if len(inside) == 0:
            return 0.0
        X = X[inside[0] :]
    return float(max(0.0, np.max((X - goal) @ u)))


# ---------------------------------------------------------------- shape and smoothness
def _derivatives(X: np.ndarray, dt: float, order: int) -> list[np.ndarray]:
    out, Y = [], _traj(X)
    for _ in range(order):
        Y = np.gradient(Y, dt, axis=0, edge_order=2)
        out.append(Y)
    return out


def curvature(X: np.ndarray, dt: float) -> np.ndarray:
    """Curvature |x'|^2 |x''|^2 - (x'.x'')^2)^(1/2) / |x'|^3 at each sample, any dimension."""
    V, Acc = _derivatives(X, dt, 2)
    vv = np.einsum("ij,ij->i", V, V)
    aa = np.einsum("ij,ij->i", Acc, Acc)
    va = np.einsum("ij,ij->i", V, Acc)
    return np.sqrt(np.maximum(vv * aa - va**2, 0.0)) / np.maximum(vv, _EPS) ** 1.5


def max_curvature(X: np.ndarray, dt: float, min_speed_fraction: float = 0.05) -> float:
    """Largest curvature where the speed is at least a fraction of the peak speed (at rest
    the curvature is undefined and blows up numerically)."""
    V = _derivatives(X, dt, 1)[0]
    speed = np.linalg.norm(V, axis=1)
    moving = speed >= min_speed_fraction * max(float(speed.max()), _EPS)
    if not np.any(moving):
        return 0.0
    return float(np.max(curvature(X, dt)[moving]))


def rms_jerk(X: np.ndarray, dt: float) -> float:
    """Root mean square of the jerk magnitude |x'''| over the samples."""
    J = _derivatives(X, dt, 3)[2]
    return float(np.sqrt(np.mean(np.sum(J**2, axis=1))))


def approach_direction(X: np.ndarray, goal: np.ndarray, radius: float) -> np.ndarray:
    """Unit direction of arrival: from where the trajectory last enters the ball of the
    given radius around the goal, towards the goal. Zero if it never leaves the ball."""
    X = _traj(X)
    goal = np.asarray(goal, dtype=float)
    dist = np.linalg.norm(X - goal, axis=1)
    outside = np.nonzero(dist > radius)[0]
    if len(outside) == 0:
        return np.zeros(X.shape[1])
    k = min(outside[-1] + 1, len(X) - 1)
    u = goal - X[k]
    return u / max(float(np.linalg.norm(u)), _EPS)


def approach_deviation_deg(
    X: np.ndarray, X_ref: np.ndarray, goal: np.ndarray, radius: float, goal_ref=None
) -> float:
    """Angle (degrees) between the arrival directions of X (at goal) and of a reference
    X_ref (at goal_ref, default the same goal), both taken at the given radius."""
    goal_ref = goal if goal_ref is None else goal_ref
    u = approach_direction(X, goal, radius)
    v = approach_direction(X_ref, goal_ref, radius)
    return float(np.degrees(np.arccos(np.clip(u @ v, -1.0, 1.0))))


def path_length(X: np.ndarray) -> float:
    """Length of the polyline through the samples."""
    return float(np.sum(np.linalg.norm(np.diff(_traj(X), axis=0), axis=1)))
