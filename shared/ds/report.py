"""What the Table III loop decided and why: one Attempt per EM fit, one TrainingReport per fit."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field


@dataclass
class Attempt:
    k: int
    restart: int
    seed: int
    log_likelihood: float
    em_iterations: int
    seconds: float
    synthetic_radius: float  # share of the data's extent
    n_synthetic: int
    stability: list[dict]  # AttractorStability.to_dict() per attractor
    regions: list[dict] = field(default_factory=list)  # RegionReport.to_dict() per attractor
    path_deviation: list[float] = field(default_factory=list)  # per demonstration
    path_detour: list[float] = field(default_factory=list)  # per demonstration (tracking.py)
    background: bool = False  # with the far-field component (background.py)
    off_path: bool = False  # passed stability and region, failed only the path tolerance
    detour: bool = False  # off the path by its detour (tracking.py), not along it
    passed: bool = False
    failure: str | None = None

    @property
    def mean_path_deviation(self) -> float:
        """Mean distance of the demonstrations to their reproductions, share of the extent."""
        return (
            float(sum(self.path_deviation) / len(self.path_deviation))
            if self.path_deviation
            else 0.0
        )

    @property
    def mean_path_detour(self) -> float:
        """Mean detour of the reproductions from the demonstrations (0 when not measured)."""
        return float(sum(self.path_detour) / len(self.path_detour)) if self.path_detour else 0.0

    def summary(self) -> str:
        verdict = "PASS" if self.passed else f"fail: {self.failure}"
        if self.path_deviation:
            verdict += f" (paths {self.mean_path_deviation:.1%})"
        fractions = ", ".join(f"{r['converged_fraction']:.0%}" for r in self.regions)
        region = f"  region converged {fractions}" if self.regions else ""
        return (
            f"K={self.k:2d} restart {self.restart} (synthetic r={self.synthetic_radius:.2f}"
            f"{', far field' if self.background else ''})"
            f"  loglik {self.log_likelihood:9.3f}"
            f"  ({self.em_iterations} EM it){region}  {self.seconds:5.2f}s  {verdict}"
        )


@dataclass
class TrainingReport:
    passed: bool
    k: int
    seconds: float
    stability: list[dict]
    regions: list[dict]
    attempts: list[Attempt]
    failure: str | None = None
    n_samples: int = 0
    n_synthetic: int = 0
    warning: str | None = None
    k_target: int | None = None  # the K held-out demonstrations support (selection.py)
    held_out_error: dict[str, float] = field(default_factory=dict)  # per K, in axis speeds

    @property
    def locally_stable(self) -> bool:
        return all(s["locally_stable"] for s in self.stability)

    @property
    def converged_fraction(self) -> float:
        return min((r["converged_fraction"] for r in self.regions), default=float("nan"))

    @property
    def volume_ratio(self) -> float:
        return min((r["volume_ratio"] for r in self.regions), default=float("nan"))

    @property
    def spurious_attractors(self) -> list[list[float]]:
        return [point for r in self.regions for point in r["spurious_attractors"]]

    def to_dict(self) -> dict:
        out = asdict(self)
        out.update(
            locally_stable=self.locally_stable,
            converged_fraction=self.converged_fraction,
            volume_ratio=self.volume_ratio,
            spurious_attractors=self.spurious_attractors,
        )
        return out

    @classmethod
    def from_dict(cls, data: dict) -> TrainingReport:
        fields = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        fields["attempts"] = [Attempt(**a) for a in data.get("attempts", [])]
        return cls(**fields)

    def summary(self, attempts: bool = True) -> str:
        """The stability report; `attempts=False` leaves out the per-attempt lines (a caller
        that already showed them as progress)."""
        lines = [a.summary() for a in self.attempts] if attempts else []
        if self.passed:
            lines.append(
                f"chose K={self.k} after {len(self.attempts)} attempts, {self.seconds:.2f}s"
            )
        else:
            lines.append(f"no model passed every check; best K={self.k}: {self.failure}")
        if self.warning:
            lines.append(f"warning: {self.warning}")
        for s in self.stability:
            eig = ", ".join(f"{v:.3g}" for v in s["jacobian_eigenvalues_real"])
            top = max(s["symmetric_eigenvalues"])
            lines.append(
                f"attractor {s['attractor']}: (A+A^T)/2 max eig {top:.3g},"
                f" Jacobian Re(eig) [{eig}], |f(x*)| {s['speed_at_attractor']:.2e},"
                f" equilibrium shift {s['equilibrium_shift']:.2e}"
            )
        for r in self.regions:
            lines.append(
                f"region C: {r['n_starts']} starts, {r['converged_fraction']:.1%} converged,"
                f" volume {r['volume_ratio']:.2f}x the data box, {r['shrinks']} shrinks,"
                f" spurious attractors: {_inside(r)} inside C,"
                f" {len(r['spurious_attractors']) - _inside(r)} outside"
            )
        return "\n".join(lines)


def _inside(region: dict) -> int:
    """Spurious attractors within the verified box (the others were cut off by shrinking)."""
    lower, upper = region["lower"], region["upper"]
    return sum(
        all(lo <= v <= hi for v, lo, hi in zip(p, lower, upper, strict=True))
        for p in region["spurious_attractors"]
    )
