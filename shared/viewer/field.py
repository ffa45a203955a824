"""What the viewer draws of a learned model: streamlines, the region C box, demonstrations.

All in the model's own coordinates; `shared.viewer.transforms.model_to_world` places them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.ds.model import StableDS
from shared.ds.rk4 import integrate_rk4

# The 12 edges of a box as pairs of corner indices; corner i has bit k set for upper in dim k.
BOX_EDGES = [(i, i | 1 << k) for i in range(8) for k in range(3) if not i & 1 << k]


def region_box(model: StableDS) -> tuple[np.ndarray, np.ndarray] | None:
    """The verified region C (lower, upper) of the first attractor, from the model's report."""
    regions = model.report.regions
    if not regions:
        return None
    return np.asarray(regions[0]["lower"], dtype=float), np.asarray(regions[0]["upper"], float)


def box_segments(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """(24, 3): the 12 edges of the box as consecutive pairs of points."""
    corners = np.array([[upper[k] if i & 1 << k else lower[k] for k in range(3)] for i in range(8)])
    return np.array([corners[j] for edge in BOX_EDGES for j in edge])


def face_seeds(lower: np.ndarray, upper: np.ndarray, per_side: int) -> np.ndarray:
    """Start points on the box's six faces: a per_side x per_side grid on each, inset a little."""
    u = (np.arange(per_side) + 0.5) / per_side
    a, b = np.meshgrid(u, u, indexing="ij")
    a, b = a.ravel(), b.ravel()
    seeds = []
    for k in range(3):
        i, j = [m for m in range(3) if m != k]
        for side in (0.0, 1.0):
            unit = np.empty((len(a), 3))
            unit[:, k], unit[:, i], unit[:, j] = side, a, b
            seeds.append(lower + unit * (upper - lower))
    return np.concatenate(seeds)


@dataclass(frozen=True)
class Streamlines:
    """Integrated paths: `paths[i]` is an (n_i, 3) polyline from seed i towards the attractor."""

    paths: list[np.ndarray]

    def segments(self) -> np.ndarray:
        """(2m, 3): every polyline as consecutive point pairs (one LineSegments object)."""
        pairs = [np.repeat(p, 2, axis=0)[1:-1] for p in self.paths if len(p) > 1]
        return np.concatenate(pairs) if pairs else np.zeros((0, 3))


def streamlines(
    model: StableDS,
    lower: np.ndarray,
    upper: np.ndarray,
    per_side: int = 3,
    steps: int = 400,
    step_fraction: float = 0.01,
) -> Streamlines:
    """Paths of the field from seeds on the faces of the box (lower, upper).

    A streamline is a curve, not a trajectory: the field is followed at unit speed (RK4 on
    f/|f|), each step `step_fraction` of the box's diagonal long, so slow regions near the
    attractor are drawn as fully as fast ones far out. A path is cut where it comes
    within one step of the attractor.
    """
    if model.dim != 3:
        raise ValueError(f"streamlines need a 3-D model, this one has {model.dim} dimensions")
    seeds = face_seeds(lower, upper, per_side)
    step = step_fraction * float(np.linalg.norm(upper - lower))

    def direction(X: np.ndarray) -> np.ndarray:
        V = model.velocity(X)
        return V / np.maximum(np.linalg.norm(V, axis=1, keepdims=True), 1e-12)

    path = integrate_rk4(direction, seeds, step, steps)  # (steps + 1, n, 3)
    attractor = model.attractors[0]
    lines = []
    for i in range(len(seeds)):
        p = path[:, i]
        finite = np.all(np.isfinite(p), axis=1)
        p = p[: np.argmin(finite)] if not finite.all() else p
        near = np.linalg.norm(p - attractor, axis=1) < step
        if near.any():
            p = np.vstack([p[: int(np.argmax(near)) + 1], attractor])
        lines.append(p)
    return Streamlines(lines)
