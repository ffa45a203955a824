"""A learned model carried into another space: x' = origin + s R (x - x*), time t' = t / c.

The map is exact on the mixture: each Gaussian over (x, x_dot) goes through the affine map
(x, x_dot) -> (origin + s R (x - x*), s c R x_dot), so the read-out becomes
f'(x') = s c R f(x* + R^T (x' - origin) / s), the same flow drawn larger or smaller, turned,
and run c times faster. With one scale s for every axis and R a rotation, every check of the
Table III loop carries over: the attractor component's A becomes c R A R^T, whose symmetric
part has the eigenvalues of A's times c (still negative), the Jacobian's eigenvalues are
multiplied by c, and region C's box maps to a box when R is a signed permutation of the
axes (the only rotations allowed here). A different scale per axis would keep the
Jacobian's eigenvalues but not the paper's symmetric-part condition, so it is refused.

The confidence map is a log density over x: it drops by d log s, and so does the threshold.
The mapped model's report is re-checked, not copied: the stability at the mapped attractor
is computed again and every start of a mesh on the mapped C's boundary is integrated again
with the mapped model (region.integrate), as the training loop does.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from shared.ds.model import StableDS
from shared.ds.region import Box, Outcome, boundary_mesh, integrate
from shared.ds.stability import check_attractor


class MappingError(ValueError):
    """A map that would not carry the model's stability over; the message says why."""


@dataclass(frozen=True)
class ModelMap:
    """x' = origin + scale R (x - source), velocities times scale * time_scale, R rotating."""

    source: np.ndarray  # (d,) the point that goes to `origin` (the model's attractor)
    origin: np.ndarray  # (d,)
    scale: float
    rotation: np.ndarray  # (d, d), a signed permutation
    time_scale: float = 1.0  # > 1: the mapped motion runs faster

    def __post_init__(self) -> None:
        R = np.asarray(self.rotation, dtype=float)
        d = len(self.source)
        if R.shape != (d, d):
            raise MappingError(f"rotation must be {d} x {d}, got {R.shape}")
        signed_permutation = np.all(np.isin(R, (-1.0, 0.0, 1.0))) and np.all(
            np.abs(R).sum(axis=0) == 1
        )
        if not signed_permutation or not np.all(np.abs(R).sum(axis=1) == 1):
            raise MappingError(
                "rotation must be a signed permutation of the axes (boxes stay boxes)"
            )
        if np.linalg.det(R) < 0:
            raise MappingError("rotation must keep handedness (det +1): flip one more axis")
        if not (self.scale > 0 and self.time_scale > 0):
            raise MappingError(
                f"scale and time_scale must be positive, got {self.scale}, {self.time_scale}"
            )

    @classmethod
    def from_axes(cls, axes: str, **fields) -> ModelMap:
        """R from a text such as "-y,x,z": where each source axis goes (x, y, z, signed)."""
        names = [a.strip() for a in axes.split(",")]
        R = np.zeros((len(names), len(names)))
        for i, name in enumerate(names):
            sign = -1.0 if name.startswith("-") else 1.0
            letter = name.lstrip("+-")
            if letter not in "xyz"[: len(names)] or len(letter) != 1:
                raise MappingError(f"axes {axes!r}: {name!r} is not one of ±x, ±y, ±z")
            R["xyz".index(letter), i] = sign
        return cls(rotation=R, **fields)

    def points(self, X: np.ndarray) -> np.ndarray:
        """Source points (n, d) or (d,) -> mapped points."""
        R = np.asarray(self.rotation, dtype=float)
        return self.origin + self.scale * (np.asarray(X, dtype=float) - self.source) @ R.T

    def velocities(self, V: np.ndarray) -> np.ndarray:
        R = np.asarray(self.rotation, dtype=float)
        return self.scale * self.time_scale * np.asarray(V, dtype=float) @ R.T

    def box(self, lower, upper) -> tuple[np.ndarray, np.ndarray]:
        a, b = self.points(np.asarray(lower)), self.points(np.asarray(upper))
        return np.minimum(a, b), np.maximum(a, b)


def map_model(model: StableDS, mapping: ModelMap) -> StableDS:
    """The model under `mapping`, with its stability and region C checked again."""
    d = model.dim
    R = np.asarray(mapping.rotation, dtype=float)
    T = np.zeros((2 * d, 2 * d))
    T[:d, :d] = mapping.scale * R
    T[d:, d:] = mapping.scale * mapping.time_scale * R
    mapped = StableDS(
        model.options.with_overrides(
            {"confidence_threshold": model.options.confidence_threshold - d * np.log(mapping.scale)}
        )
    )
    mapped.weights_ = model.weights_.copy()
    means = model.means_.copy()
    means[:, :d] = mapping.points(model.means_[:, :d])
    means[:, d:] = mapping.velocities(model.means_[:, d:])
    mapped.means_ = means
    mapped.covariances_ = np.einsum("ij,kjl,ml->kim", T, model.covariances_, T)
    mapped.attractors_ = mapping.points(model.attractors_).reshape(-1, d)
    mapped.attractor_components_ = list(model.attractor_components_)
    mapped.background_components_ = list(model.background_components_)
    mapped.data_hash_ = model.data_hash_
    mapped._build()
    mapped.report_ = _mapped_report(model, mapped, mapping)
    return mapped


def _mapped_report(model: StableDS, mapped: StableDS, mapping: ModelMap):
    report = copy.deepcopy(model.report_)
    report.stability = [
        check_attractor(mapped.dynamics_, x, k).to_dict()
        for x, k in zip(mapped.attractors_, mapped.attractor_components_, strict=True)
    ]
    report.regions = [_mapped_region(mapped, r, mapping, i) for i, r in enumerate(report.regions)]
    report.attempts = []  # they were the source model's fits
    report.passed = bool(
        report.passed
        and all(s["locally_stable"] for s in report.stability)
        and all(r["passed"] for r in report.regions)
    )
    if not report.passed and report.failure is None:
        report.failure = "the mapped model failed its re-check"
    return report


def _mapped_region(mapped: StableDS, region: dict, mapping: ModelMap, index: int) -> dict:
    out = dict(region)
    for low, high in (
        ("lower", "upper"),
        ("initial_lower", "initial_upper"),
        ("data_lower", "data_upper"),
    ):
        out[low], out[high] = (v.tolist() for v in mapping.box(region[low], region[high]))
    out["attractor"] = mapping.points(np.asarray(region["attractor"])).tolist()
    out["spurious_attractors"] = [
        mapping.points(np.asarray(p)).tolist() for p in region["spurious_attractors"]
    ]
    # Integrate the mapped model from a mesh on the mapped C's boundary, as training does.
    options = mapped.options.region
    box = Box(np.array(out["lower"]), np.array(out["upper"]))
    data_extent = float(np.max(np.subtract(out["data_upper"], out["data_lower"])))
    mesh = boundary_mesh(
        box, options.mesh_per_dim, options.max_starts, options.interior, np.random.default_rng(0)
    )
    speed = float(np.median(np.linalg.norm(mapped.velocity(mesh), axis=1)))
    # RK4 steps well inside its stability limit at the attractor (elsewhere the training
    # loop's cap on the distance moved per step keeps them short).
    fastest = float(np.abs(np.linalg.eigvals(mapped.jacobian(mapped.attractors_[index]))).max())
    run = integrate(
        mapped.velocity,
        mesh,
        mapped.attractors_,
        box,
        options.convergence_tolerance * data_extent,
        options.stall_speed * speed,
        dt_max=0.5 / fastest,
        options=options,
    )
    good = (run.outcome == Outcome.CONVERGED) & (run.reached == index)
    out["n_starts"] = len(mesh)
    out["converged_fraction"] = float(good.mean())
    out["counts"] = {o.name.lower(): int(np.sum(run.outcome == o)) for o in Outcome}
    out["passed"] = bool(region["passed"] and good.all())
    if not good.all():
        out["failure"] = (
            f"{int((~good).sum())} of {len(mesh)} mapped boundary starts do not converge"
        )
    return out
