"""Closed-loop robot runs against demonstrations and against each other (numpy only).

A run is a path sampled at simulation times (the lock-step loop's ticks, not exactly a
fixed grid); a demonstration is sampled at its own times. `at_times` resamples a run at
a demonstration's times from each one's start (the run held at its last sample once it
has stopped), so that Table IV's time-aligned metrics apply.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial.distance import directed_hausdorff

from shared.eval.table_iv import table_iv_metrics


def at_times(t_run: np.ndarray, x_run: np.ndarray, t: np.ndarray) -> np.ndarray:
    """`x_run` (n, d) at times `t` (s from the run's start), linearly interpolated, held
    at the first and last samples outside the run."""
    t_run = np.asarray(t_run, dtype=float)
    x_run = np.asarray(x_run, dtype=float)
    return np.stack(
        [np.interp(t, t_run - t_run[0], x_run[:, k]) for k in range(x_run.shape[1])], axis=1
    )


def velocities(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """(n, d) by central differences over uneven times."""
    if len(t) < 2:
        return np.zeros_like(np.asarray(x, dtype=float))
    return np.gradient(np.asarray(x, dtype=float), np.asarray(t, dtype=float), axis=0)


def metrics_against_demos(
    runs: Sequence[tuple[np.ndarray, np.ndarray]],
    demos: Sequence[tuple[np.ndarray, np.ndarray]],
    scale: float = 1.0,
) -> dict[str, float]:
    """Table IV's MPP..CPV of runs (t, x) against demonstrations (t, x), pair by pair.

    Each run is compared at its demonstration's times (from each one's start); velocities
    are central differences of each, the run's over its own times before resampling.
    `scale` multiplies every length first (100: centimetres from metres).
    """
    learned_x, true_x, learned_v, true_v = [], [], [], []
    for (t_run, x_run), (t_demo, x_demo) in zip(runs, demos, strict=True):
        t_demo = np.asarray(t_demo, dtype=float) - t_demo[0]
        x_run, x_demo = scale * np.asarray(x_run, float), scale * np.asarray(x_demo, float)
        learned_x.append(at_times(t_run, x_run, t_demo))
        true_x.append(x_demo)
        learned_v.append(at_times(t_run, velocities(t_run - t_run[0], x_run), t_demo))
        true_v.append(velocities(t_demo, x_demo))
    return table_iv_metrics(learned_x, true_x, learned_v, true_v)


def deviation(path: np.ndarray, reference: np.ndarray) -> float:
    """How far `path` strays from `reference`: the largest distance from a point of
    `path` to the nearest point of `reference` (the directed Hausdorff distance; both
    (n, 3), any sampling)."""
    return float(directed_hausdorff(np.asarray(path, float), np.asarray(reference, float))[0])


def plane_grid(lower: np.ndarray, upper: np.ndarray, height: float, n: int) -> np.ndarray:
    """(n * n, 3) points on the horizontal plane z = `height`, an n x n grid over the
    rectangle [lower, upper] of (x, y), row by row."""
    xs = np.linspace(lower[0], upper[0], n)
    ys = np.linspace(lower[1], upper[1], n)
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    return np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, height)])


def box_distance(points: np.ndarray, boxes: Sequence[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """(n,) distance from each point to the nearest of the axis-aligned boxes (lo, hi);
    0 inside one; infinity with no boxes."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    nearest = np.full(len(points), np.inf)
    for lo, hi in boxes:
        outside = np.maximum(np.asarray(lo) - points, 0.0) + np.maximum(
            points - np.asarray(hi), 0.0
        )
        nearest = np.minimum(nearest, np.linalg.norm(outside, axis=1))
    return nearest


def object_boxes(objects) -> list[tuple[np.ndarray, np.ndarray]]:
    """Axis-aligned bounds (lo, hi) of scene objects (shared.robots.scene.SceneObject):
    a box's full extents, a sphere's or a cylinder's radius every way (a cylinder's
    height along z), orientation ignored (every task object stands upright)."""
    boxes = []
    for obj in objects:
        if obj.shape == "box":
            half = np.array(obj.size) / 2
        elif obj.shape == "cylinder":
            half = np.array([obj.size[0], obj.size[0], obj.size[1] / 2])
        else:
            half = np.full(3, obj.size[0])
        centre = np.array(obj.position, dtype=float)
        boxes.append((centre - half, centre + half))
    return boxes
