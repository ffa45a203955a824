"""The region of applicability C (Sec. III-D2, Figs. 3 and 13 of the paper).

C starts as the data's bounding box widened by an expansion factor. Starts on a uniform
mesh of its boundary (and optionally its interior), plus every demonstration's start, are
integrated all at once, as one array, until each has converged, stalled, left C or run
out of time. Faces whose starts fail move inwards, never past the data, until every start
converges; stall points are clustered and reported as spurious attractors.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from enum import IntEnum

import numpy as np
from scipy.cluster.hierarchy import fclusterdata

from shared.ds.options import RegionOptions
from shared.ds.rk4 import Field, rk4_step


class Outcome(IntEnum):
    CONVERGED = 0  # reached the attractor of this region
    OTHER_ATTRACTOR = 1  # reached another of the model's attractors
    STALLED = 2  # stopped away from every attractor: a spurious attractor
    LEFT = 3  # left C (with a margin)
    TIMEOUT = 4  # still moving when the step budget ran out


@dataclass
class Box:
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def around(cls, X: np.ndarray, expansion: float = 0.0) -> Box:
        lower, upper = X.min(axis=0), X.max(axis=0)
        # A flat dimension (a straight-line demonstration) still gets some width.
        extent = np.maximum(upper - lower, 1e-3 * max(float((upper - lower).max()), 1e-12))
        middle = 0.5 * (lower + upper)
        half = 0.5 * extent * (1.0 + 2.0 * expansion)
        return cls(middle - half, middle + half)

    @property
    def extent(self) -> np.ndarray:
        return self.upper - self.lower

    @property
    def volume(self) -> float:
        return float(np.prod(self.extent))

    def contains(self, X: np.ndarray, margin: float = 0.0) -> np.ndarray:
        pad = margin * self.extent
        return np.all((self.lower - pad <= X) & (self.upper + pad >= X), axis=-1)

    def copy(self) -> Box:
        return Box(self.lower.copy(), self.upper.copy())


@dataclass
class Integration:
    outcome: np.ndarray  # (n,) Outcome codes
    end: np.ndarray  # (n, d) last positions
    reached: np.ndarray  # (n,) index of the attractor reached, -1 if none


@dataclass
class RegionReport:
    attractor: list[float]
    lower: list[float]  # the verified C
    upper: list[float]
    initial_lower: list[float]
    initial_upper: list[float]
    data_lower: list[float]
    data_upper: list[float]
    volume_ratio: float  # vol(C) / vol(data box)
    n_starts: int
    counts: dict[str, int]  # outcome name -> number of mesh starts, in the verified C
    converged_fraction: float
    demo_starts_failed: list[int]
    spurious_attractors: list[list[float]] = field(default_factory=list)
    shrinks: int = 0
    passed: bool = False
    failure: str | None = None

    def to_dict(self) -> dict:
        return asdict(self)


def boundary_mesh(box: Box, n: int, max_starts: int, interior: bool, rng: np.random.Generator):
    """Nodes of a uniform n^d mesh on the boundary of `box` (all nodes if `interior`)."""
    d = len(box.lower)
    if n**d <= max_starts or d == 1:
        grids = [np.linspace(lo, hi, n) for lo, hi in zip(box.lower, box.upper, strict=True)]
        nodes = np.stack(np.meshgrid(*grids, indexing="ij"), axis=-1).reshape(-1, d)
        index = np.stack(np.meshgrid(*[np.arange(n)] * d, indexing="ij"), -1).reshape(-1, d)
        on_face = np.any((index == 0) | (index == n - 1), axis=1)
        return nodes if interior else nodes[on_face]
    # Too many nodes in high dimension: uniform random points on random faces instead.
    points = rng.uniform(box.lower, box.upper, size=(max_starts, d))
    if not interior:
        face_dim = rng.integers(d, size=max_starts)
        upper_side = rng.random(max_starts) < 0.5
        rows = np.arange(max_starts)
        points[rows, face_dim] = np.where(upper_side, box.upper[face_dim], box.lower[face_dim])
    return points


def integrate(
    velocity: Field,
    starts: np.ndarray,
    attractors: np.ndarray,
    box: Box,
    tolerance: float,
    stall_speed: float,
    dt_max: float,
    options: RegionOptions,
) -> Integration:
    """RK4 on all starts at once; each start keeps its own step so fast ones stay accurate.

    A start's step is dt_max, shortened so that it moves at most `step_length` of C's
    diagonal. Finished starts drop out of the batch.
    """
    n = len(starts)
    x = np.array(starts, dtype=float)
    outcome = np.full(n, Outcome.TIMEOUT, dtype=int)
    reached = np.full(n, -1, dtype=int)
    slow_checks = np.zeros(n, dtype=int)
    active = np.arange(n)
    max_move = options.step_length * float(np.linalg.norm(box.extent))
    for step in range(options.max_steps):
        xa = x[active]
        k1 = velocity(xa)
        speed = np.linalg.norm(k1, axis=1)
        if step % 5 == 0:
            finished = _classify(xa, speed, attractors, box, tolerance, stall_speed, options)
            slow_checks[active] = np.where(finished == -2, slow_checks[active] + 1, 0)
            # A start must stay slow for three checks in a row to count as stalled.
            finished[(finished == -2) & (slow_checks[active] < 3)] = -1
            done = finished != -1
            for code, where in _outcomes(finished[done], attractors):
                outcome[active[done][where]] = code
            reached[active[done]] = np.maximum(finished[done], -1)
            active, xa, k1, speed = active[~done], xa[~done], k1[~done], speed[~done]
            if len(active) == 0:
                break
        dt = np.minimum(dt_max, max_move / np.maximum(speed, 1e-300))[:, None]
        x[active] = rk4_step(velocity, xa, dt, k1)
    return Integration(outcome=outcome, end=x, reached=reached)


def _classify(x, speed, attractors, box, tolerance, stall_speed, options) -> np.ndarray:
    """Per start: index of the attractor reached, -1 still going, -2 slow, -3 left C."""
    dist = np.linalg.norm(x[:, None, :] - attractors[None], axis=2)
    nearest = dist.argmin(axis=1)
    status = np.where(dist[np.arange(len(x)), nearest] < tolerance, nearest, -1)
    status[(status == -1) & (speed < stall_speed)] = -2
    status[(status == -1) & ~box.contains(x, options.leave_margin)] = -3
    return status


def _outcomes(finished: np.ndarray, attractors: np.ndarray):
    """(code, mask) pairs; attractor indices stand for CONVERGED until the caller knows."""
    yield Outcome.CONVERGED, finished >= 0
    yield Outcome.STALLED, finished == -2
    yield Outcome.LEFT, finished == -3


def verify_region(
    velocity: Field,
    attractors: np.ndarray,
    index: int,
    data: np.ndarray,
    demo_starts: np.ndarray,
    typical_speed: float,
    dt_max: float,
    options: RegionOptions,
    rng: np.random.Generator,
) -> RegionReport:
    """Estimate C for attractor `index` from its data; see the module docstring."""
    data_box = Box.around(data)
    box = Box.around(data, options.expansion)
    initial = box.copy()
    scale = float(data_box.extent.max())
    tolerance = options.convergence_tolerance * scale
    stall_speed = options.stall_speed * typical_speed
    stall_points: list[np.ndarray] = []
    report = None
    for shrink in range(options.max_shrinks + 1):
        mesh = boundary_mesh(box, options.mesh_per_dim, options.max_starts, options.interior, rng)
        starts = np.concatenate([mesh, demo_starts])
        run = integrate(velocity, starts, attractors, box, tolerance, stall_speed, dt_max, options)
        good = (run.outcome == Outcome.CONVERGED) & (run.reached == index)
        outcome = np.where(
            (run.outcome == Outcome.CONVERGED) & ~good, Outcome.OTHER_ATTRACTOR, run.outcome
        )
        stalled = run.end[outcome == Outcome.STALLED]
        stall_points.extend(stalled)
        mesh_good, demo_good = good[: len(mesh)], good[len(mesh) :]
        report = RegionReport(
            attractor=attractors[index].tolist(),
            lower=box.lower.tolist(),
            upper=box.upper.tolist(),
            initial_lower=initial.lower.tolist(),
            initial_upper=initial.upper.tolist(),
            data_lower=data_box.lower.tolist(),
            data_upper=data_box.upper.tolist(),
            volume_ratio=box.volume / data_box.volume,
            n_starts=len(mesh),
            counts={o.name.lower(): int(np.sum(outcome[: len(mesh)] == o)) for o in Outcome},
            converged_fraction=float(mesh_good.mean()),
            demo_starts_failed=np.flatnonzero(~demo_good).tolist(),
            spurious_attractors=_cluster(stall_points, 0.05 * scale),
            shrinks=shrink,
        )
        inside = stalled[data_box.contains(stalled)] if len(stalled) else stalled
        if len(inside):
            near = np.round(inside[0], 4).tolist()
            report.failure = f"a spurious attractor near {near} lies among the data"
            return report
        if not demo_good.all():
            first = report.demo_starts_failed[0]
            report.failure = f"the rollout from demonstration {first}'s start does not converge"
            return report
        if mesh_good.all():
            report.passed = True
            return report
        if not _shrink(box, initial, data_box, mesh[~mesh_good], stalled, options.shrink_fraction):
            break
    report.failure = "C cannot shrink further without cutting into the training data"
    return report


def _shrink(box: Box, initial: Box, data_box: Box, failed: np.ndarray, stalled, fraction) -> bool:
    """Move the faces that failing starts lie on (and that enclose stall points) inwards.

    Returns False when no face can move: C already hugs the data where it fails.
    """
    moved = False
    on_lower = np.isclose(failed, box.lower, rtol=0, atol=1e-9 * np.abs(box.extent).max())
    on_upper = np.isclose(failed, box.upper, rtol=0, atol=1e-9 * np.abs(box.extent).max())
    for dim in range(len(box.lower)):
        if on_lower[:, dim].any() and box.lower[dim] < data_box.lower[dim]:
            step = fraction * (data_box.lower[dim] - initial.lower[dim])
            box.lower[dim] = min(box.lower[dim] + step, data_box.lower[dim])
            moved = True
        if on_upper[:, dim].any() and box.upper[dim] > data_box.upper[dim]:
            step = fraction * (initial.upper[dim] - data_box.upper[dim])
            box.upper[dim] = max(box.upper[dim] - step, data_box.upper[dim])
            moved = True
    # A stall point between the data and C's boundary: cut C halfway to it.
    for point in stalled:
        if not box.contains(point[None])[0]:
            continue
        below, above = data_box.lower - point, point - data_box.upper
        excess = np.maximum(below, above) / data_box.extent
        dim = int(excess.argmax())
        if below[dim] > 0:
            box.lower[dim] = max(box.lower[dim], 0.5 * (point[dim] + data_box.lower[dim]))
            moved = True
        elif above[dim] > 0:
            box.upper[dim] = min(box.upper[dim], 0.5 * (point[dim] + data_box.upper[dim]))
            moved = True
    return moved


def _cluster(points: Sequence[np.ndarray], distance: float) -> list[list[float]]:
    """Centres of groups of stall points closer than `distance`: one per spurious attractor."""
    if len(points) == 0:
        return []
    points = np.asarray(points)
    if len(points) == 1:
        return [points[0].tolist()]
    labels = fclusterdata(points, t=distance, criterion="distance", method="single")
    return [points[labels == label].mean(axis=0).tolist() for label in np.unique(labels)]
