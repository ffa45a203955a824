"""The paper's five theoretical dynamical systems (Sec. IV-A, Eqs. 13-17) as code.

Each `DynamicalSystem` has the right-hand side `f(X)` exactly as printed (vectorised on
(n, d)), a box `region` [lo, hi] around one stable equilibrium, the equilibria computed
numerically (with Jacobian eigenvalues), and generators of demonstrations (started on the
region's boundary) and of reference trajectories, clean or with the signal-dependent noise
of Table IV's note [1]: xi_dot = f(xi) + sigma^2 gamma (xi - xi*), gamma ~ N(0, I).

Where the printed text disagrees with the printed equations (checked numerically):
- System 2 as printed has a stable node at (353.63, 0.9637), a saddle at (400, 0.5) and a
  stable focus at (441.15, 0.0885), not the stated (335, 0.089) stable / (489, 0.5) unstable.
  The printed region [0, 400] x [-2, 2] has the saddle on its corner and, above x1 ~ 372,
  boundary points that flow to the other attractor; we use [0, 360] x [-2, 2].
- System 3 has the stated equilibria, but the printed region [-1.5, 1] x [-1.5, 0.5]
  contains the saddle (-1, 0) and points that escape to infinity. We scale the printed box
  about the origin by the largest factor (0.5) that keeps its boundary in the basin of the
  origin: [-0.75, 0.5] x [-0.75, 0.25].
- System 5 as printed has no equilibrium at the stated [12.98, -7.75, -2.5213] (f there is
  about (54.8, -1.4, 0.0013)) and none in the printed region [-20, 30] x [-11, -5] x
  [-10, 2]. It has two stable equilibria, B ~ (3.1746, -1.3506, 0.4735) (a node) and
  A ~ (0.0948, 1.0872, 2.2693) (a focus), and two unstable ones, (0, 0, 0) and
  (12.896, -3.1257, 6.6445). We use the printed box's shape (its offsets from the stated
  attractor) scaled by 0.25 about B, and, for the two-attractor experiment of Fig. 15, by
  0.05 about A (the largest factors, with a margin, whose boundary stays in each basin).
- Systems 1 and 4 are as printed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import root

from shared.ds.demos import Demonstration
from shared.ds.rk4 import rk4_step
from shared.eval.trajectory_metrics import path_length

MESH_PER_DIM = 10  # of the boundary mesh on which region_convergence measures a model
CONVERGED_TOL = 1e-2  # of the region's extent, per dimension, at the end of that check


@dataclass(frozen=True)
class Equilibrium:
    """A point where f = 0, with the eigenvalues of the Jacobian of f there."""

    x: np.ndarray
    eigenvalues: np.ndarray

    @property
    def stable(self) -> bool:
        """Asymptotically stable by linearisation: every eigenvalue has negative real part."""
        return bool(np.all(self.eigenvalues.real < 0))

    @property
    def kind(self) -> str:
        re = self.eigenvalues.real
        if np.all(re < 0):
            return "stable focus" if np.any(self.eigenvalues.imag != 0) else "stable node"
        if np.all(re > 0):
            return "unstable"
        return "saddle"


@dataclass
class DynamicalSystem:
    """A theoretical system xi_dot = f(xi) with the region and the target we learn it in.

    f: right-hand side, (n, d) -> (n, d). region: (lo, hi) bounds of the box. target: the
    stable equilibrium the region is chosen around (refined by a root finder). seeds: start
    points for the equilibrium search (besides a grid over `search_box`). dt: sampling step of
    demonstrations and reference trajectories; duration: their maximum length in seconds.
    """

    name: str
    f_raw: Callable[[np.ndarray], np.ndarray]
    region_lo: np.ndarray
    region_hi: np.ndarray
    target_guess: np.ndarray
    n_demos: int = 6
    dt: float = 0.01
    duration: float = 20.0
    substeps: int = 4
    search_box: tuple[np.ndarray, np.ndarray] | None = None
    seeds: Sequence[np.ndarray] = ()
    paper_region: str = ""
    paper_equilibria: str = ""
    note: str = ""
    _equilibria: list[Equilibrium] | None = field(default=None, repr=False)
    _target: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.region_lo = np.asarray(self.region_lo, dtype=float)
        self.region_hi = np.asarray(self.region_hi, dtype=float)
        self.target_guess = np.asarray(self.target_guess, dtype=float)

    # --- the dynamics -------------------------------------------------------------------
    @property
    def dim(self) -> int:
        return self.region_lo.shape[0]

    @property
    def extent(self) -> np.ndarray:
        return self.region_hi - self.region_lo

    def f(self, X: np.ndarray) -> np.ndarray:
        """The printed right-hand side at X of shape (n, d) or (d,)."""
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            return self.f_raw(X[None, :])[0]
        return self.f_raw(X)

    def jacobian(self, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
        """Central-difference Jacobian of f at x, steps scaled by the region's extent."""
        x = np.asarray(x, dtype=float)
        steps = h * np.maximum(self.extent, 1.0)
        J = np.empty((self.dim, self.dim))
        for i in range(self.dim):
            e = np.zeros(self.dim)
            e[i] = steps[i]
            J[:, i] = (self.f(x + e) - self.f(x - e)) / (2 * steps[i])
        return J

    # --- equilibria ---------------------------------------------------------------------
    @property
    def equilibria(self) -> list[Equilibrium]:
        """All equilibria found by a root finder from a grid over the search box and seeds."""
        if self._equilibria is None:
            self._equilibria = find_equilibria(self)
        return self._equilibria

    @property
    def target(self) -> np.ndarray:
        """The stable equilibrium the region is built around (the attractor to learn)."""
        if self._target is None:
            self._target = _refine(self, self.target_guess)
        return self._target

    def in_region(self, X: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        X = np.atleast_2d(X)
        slack = tol * self.extent
        return np.all((self.region_lo - slack <= X) & (self.region_hi + slack >= X), axis=1)

    # --- trajectories -------------------------------------------------------------------
    def integrate(
        self,
        starts: np.ndarray,
        steps: int | None = None,
        noise_sigma2: float = 0.0,
        random_state: int | np.random.Generator | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Trajectories from each start, sampled every `dt`: positions and velocities.

        Returns X, V of shape (n, steps + 1, d). Clean: fixed-step RK4 with `substeps` per
        sample; V = f(X). Noisy (note [1] of Table IV): the velocity of each sample is
        v = f(x) + sigma^2 gamma (x - target), gamma ~ N(0, I) drawn per sample and per
        dimension, held over the sample interval, and the positions follow it (explicit Euler
        on the noisy velocity at each sub-step); V is the noisy velocity.
        """
        starts = np.atleast_2d(np.asarray(starts, dtype=float))
        steps = int(round(self.duration / self.dt)) if steps is None else int(steps)
        rng = np.random.default_rng(random_state)
        n, d = starts.shape
        X = np.empty((n, steps + 1, d))
        V = np.empty((n, steps + 1, d))
        x = starts.copy()
        h = self.dt / self.substeps
        for k in range(steps + 1):
            X[:, k] = x
            if noise_sigma2 > 0:
                eta = noise_sigma2 * rng.standard_normal((n, d)) * (x - self.target)
                V[:, k] = self.f_raw(x) + eta
                if k == steps:
                    break
                for _ in range(self.substeps):
                    x = x + h * (self.f_raw(x) + eta)
                x = np.where(np.isfinite(x), x, np.nan)
            else:
                V[:, k] = self.f_raw(x)
                if k == steps:
                    break
                x = rk4(self.f_raw, x, h, self.substeps)
        return X, V

    def trajectories(
        self,
        starts: np.ndarray,
        noise_sigma2: float = 0.0,
        random_state: int | np.random.Generator | None = None,
        tol: float = 1e-3,
    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(t, X, V) per start, cut once the clean trajectory is within `tol` of the target.

        The distance is measured per dimension relative to the region's extent (the infinity
        norm of (x - target) / extent); noisy trajectories are cut at the same condition or at
        `duration`.
        """
        X, V = self.integrate(starts, noise_sigma2=noise_sigma2, random_state=random_state)
        out = []
        for i in range(X.shape[0]):
            dist = np.max(np.abs(X[i] - self.target) / self.extent, axis=1)
            done = np.flatnonzero(dist < tol)
            end = int(done[0]) + 1 if done.size else X.shape[1]
            end = max(end, 10)
            t = np.arange(end) * self.dt
            out.append((t, X[i, :end], V[i, :end]))
        return out

    def boundary_starts(
        self,
        n: int,
        random_state: int | np.random.Generator | None = None,
        margin: float = 0.1,
    ) -> np.ndarray:
        """n well-spread points on the faces of the region that do not hold the target.

        Candidates are drawn uniformly (area-weighted) on the eligible faces, kept off the
        faces that hold the target by `margin` of the extent (a start there flows straight
        along the face, e.g. down an axis), and n of them are chosen by farthest-point
        sampling in coordinates scaled by the region's extent.
        """
        rng = np.random.default_rng(random_state)
        holds = [
            [abs(self.target[a] - b) <= 1e-6 * self.extent[a] for b in (lo, hi)]
            for a, lo, hi in zip(range(self.dim), self.region_lo, self.region_hi, strict=True)
        ]
        lo = self.region_lo + margin * self.extent * np.array([h[0] for h in holds])
        hi = self.region_hi - margin * self.extent * np.array([h[1] for h in holds])
        faces = []
        for axis in range(self.dim):
            for side in (0, 1):
                if not holds[axis][side]:
                    area = np.prod(np.delete(hi - lo, axis))
                    faces.append((axis, side, area))
        weights = np.array([a for _, _, a in faces])
        counts = rng.multinomial(4000, weights / weights.sum())
        cands = []
        for (axis, side, _), count in zip(faces, counts, strict=True):
            P = lo + rng.random((count, self.dim)) * (hi - lo)
            P[:, axis] = self.region_hi[axis] if side else self.region_lo[axis]
            cands.append(P)
        C = np.concatenate(cands)
        Z = (C - self.region_lo) / self.extent
        chosen = [int(rng.integers(len(C)))]
        dist = np.linalg.norm(Z - Z[chosen[0]], axis=1)
        for _ in range(n - 1):
            chosen.append(int(np.argmax(dist)))
            dist = np.minimum(dist, np.linalg.norm(Z - Z[chosen[-1]], axis=1))
        return C[chosen]

    def random_starts(
        self, n: int, random_state: int | np.random.Generator | None = None
    ) -> np.ndarray:
        """n points drawn uniformly in the region (the test starts of Table IV)."""
        rng = np.random.default_rng(random_state)
        return self.region_lo + rng.random((n, self.dim)) * self.extent

    def demonstrations(
        self,
        n: int | None = None,
        random_state: int | np.random.Generator | None = 0,
        noise_sigma2: float = 0.0,
        starts: np.ndarray | None = None,
    ) -> list[Demonstration]:
        """Demonstrations from the region's boundary, integrated with the true dynamics."""
        rng = np.random.default_rng(random_state)
        n = self.n_demos if n is None else n
        starts = self.boundary_starts(n, rng) if starts is None else np.atleast_2d(starts)
        trajs = self.trajectories(starts, noise_sigma2=noise_sigma2, random_state=rng)
        return [Demonstration(t=t, x=X, v=V, label=i) for i, (t, X, V) in enumerate(trajs)]


def rk4(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, h: float, n: int) -> np.ndarray:
    """n classical Runge-Kutta steps of size h for x' = f(x), x of shape (m, d)."""
    for _ in range(n):
        x = rk4_step(f, x, h)
    return x


def _refine(system: DynamicalSystem, guess: np.ndarray) -> np.ndarray:
    sol = root(lambda x: system.f(x), np.asarray(guess, dtype=float), tol=1e-13)
    if not (sol.success or np.max(np.abs(system.f(sol.x))) < 1e-9):
        raise RuntimeError(f"{system.name}: no equilibrium found near {guess}")
    return sol.x


def find_equilibria(system: DynamicalSystem, grid: int | None = None) -> list[Equilibrium]:
    """Equilibria of f by a root finder started from a grid over the search box and seeds."""
    grid = grid or (9 if system.dim <= 2 else 6)
    lo, hi = system.search_box or (system.region_lo, system.region_hi)
    axes = [np.linspace(a, b, grid) for a, b in zip(lo, hi, strict=True)]
    starts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, system.dim)
    starts = np.concatenate(
        [starts, np.atleast_2d(system.target_guess), *map(np.atleast_2d, system.seeds)]
    )
    scale = np.maximum(np.abs(hi - lo), 1.0)
    found: list[np.ndarray] = []
    with np.errstate(all="ignore"):
        for x0 in starts:
            sol = root(lambda x: system.f(x), x0, tol=1e-13)
            x = sol.x
            if not np.all(np.isfinite(x)) or np.max(np.abs(system.f(x))) > 1e-8:
                continue
            if all(np.max(np.abs(x - y) / scale) > 1e-6 for y in found):
                found.append(x)
    found.sort(key=lambda x: tuple(x))
    return [Equilibrium(x=x, eigenvalues=np.linalg.eigvals(system.jacobian(x))) for x in found]


# --- the five systems as printed ------------------------------------------------------------


def _f1(X: np.ndarray) -> np.ndarray:
    x1, x2 = X[:, 0], X[:, 1]
    return np.stack([-x1 + 2 * x1**2 * x2, -x2], axis=1)


def _exp_term(x1: np.ndarray) -> np.ndarray:
    """exp((25 x1 - 1e4) / x1), continued by its limit 0 at x1 <= 0 (x1 -> 0+)."""
    with np.errstate(all="ignore"):
        safe = np.where(x1 > 0, x1, 1.0)
        return np.where(x1 > 0, np.exp(np.minimum((25 * safe - 1e4) / safe, 700.0)), 0.0)


def _f2(X: np.ndarray) -> np.ndarray:
    x1, x2 = X[:, 0], X[:, 1]
    e = _exp_term(x1)
    return np.stack([700 - 2 * x1 + 200 * x2 * e, 1 - x2 - x2 * e], axis=1)


def _f3(X: np.ndarray) -> np.ndarray:
    x1, x2 = X[:, 0], X[:, 1]
    return np.stack([-x2, x1 - x1**3 - x2], axis=1)


def _f4(X: np.ndarray) -> np.ndarray:
    x1, x2 = X[:, 0], X[:, 1]
    return np.stack([-x1, -x1 * np.cos(x1) - x2], axis=1)


def _f5(X: np.ndarray) -> np.ndarray:
    x1, x2, x3 = X[:, 0], X[:, 1], X[:, 2]
    return np.stack([-x1 - x2 + x2**2, x1 + 10 * np.cos(x2) * x2 - x3**2, x1 + 2 * x2 - x3], axis=1)


# System 5's printed box, as offsets from its stated attractor [12.98, -7.75, -2.5213].
_S5_LO_OFF = np.array([-20.0, -11.0, -10.0]) - np.array([12.98, -7.75, -2.5213])
_S5_HI_OFF = np.array([30.0, -5.0, 2.0]) - np.array([12.98, -7.75, -2.5213])
S5_B = np.array([3.1746, -1.3506, 0.4735])
S5_A = np.array([0.0948, 1.0872, 2.2693])


def _box_about(center: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    return np.round(center + scale * _S5_LO_OFF, 2), np.round(center + scale * _S5_HI_OFF, 2)


def make_systems() -> dict[str, DynamicalSystem]:
    """The five systems of Sec. IV-A, keyed by name (system1 ... system5)."""
    s5_lo, s5_hi = _box_about(S5_B, 0.25)
    return {
        "system1": DynamicalSystem(
            name="system1",
            f_raw=_f1,
            region_lo=[-4.0, 0.0],
            region_hi=[0.0, 2.0],
            target_guess=[0.0, 0.0],
            duration=12.0,
            search_box=(np.array([-4.0, 0.0]), np.array([0.0, 2.0])),
            paper_region="[-4, 0] x [0, 2]",
            paper_equilibria="single stable equilibrium at the origin",
            note="as printed",
        ),
        "system2": DynamicalSystem(
            name="system2",
            f_raw=_f2,
            region_lo=[0.0, -2.0],
            region_hi=[360.0, 2.0],
            target_guess=[353.63, 0.9637],
            duration=12.0,
            search_box=(np.array([1.0, -2.0]), np.array([600.0, 2.0])),
            seeds=[np.array([400.0, 0.5]), np.array([441.0, 0.09])],
            paper_region="[0, 400] x [-2, 2]",
            paper_equilibria="stable (335, 0.089), unstable (489, 0.5)",
            note="region cut to x1 <= 360: saddle at (400, 0.5), other basin beyond x1 ~ 372",
        ),
        "system3": DynamicalSystem(
            name="system3",
            f_raw=_f3,
            region_lo=[-0.75, -0.75],
            region_hi=[0.5, 0.25],
            target_guess=[0.0, 0.0],
            duration=25.0,
            search_box=(np.array([-2.0, -2.0]), np.array([2.0, 2.0])),
            paper_region="[-1.5, 1] x [-1.5, 0.5]",
            paper_equilibria="stable (0, 0), unstable (-1, 0) and (1, 0)",
            note="printed box scaled by 0.5 about the origin to stay in its basin",
        ),
        "system4": DynamicalSystem(
            name="system4",
            f_raw=_f4,
            region_lo=[-20.0, -4.0],
            region_hi=[0.0, 4.0],
            target_guess=[0.0, 0.0],
            duration=12.0,
            search_box=(np.array([-20.0, -4.0]), np.array([0.0, 4.0])),
            paper_region="[-20, 0] x [-4, 4]",
            paper_equilibria="globally asymptotically stable at the origin",
            note="as printed",
        ),
        "system5": DynamicalSystem(
            name="system5",
            f_raw=_f5,
            region_lo=s5_lo,
            region_hi=s5_hi,
            target_guess=S5_B,
            n_demos=10,
            duration=15.0,
            search_box=(np.array([-5.0, -5.0, -5.0]), np.array([15.0, 5.0, 10.0])),
            seeds=[S5_A, np.zeros(3), np.array([12.896, -3.1257, 6.6445])],
            paper_region="[-20, 30] x [-11, -5] x [-10, 2]",
            paper_equilibria="single attractor at (12.98, -7.75, -2.5213)",
            note="printed box shape scaled by 0.25 about the stable node B",
        ),
    }


def system5_second_attractor() -> DynamicalSystem:
    """System 5 around its other stable equilibrium A (the focus), for Fig. 15."""
    lo, hi = _box_about(S5_A, 0.05)
    base = make_systems()["system5"]
    return DynamicalSystem(
        name="system5_A",
        f_raw=_f5,
        region_lo=lo,
        region_hi=hi,
        target_guess=S5_A,
        n_demos=10,
        duration=10.0,
        search_box=base.search_box,
        seeds=base.seeds,
        paper_region="(not printed)",
        paper_equilibria="second attractor of Fig. 15",
        note="printed box shape scaled by 0.05 about the stable focus A",
    )


SYSTEM_NAMES = ("system1", "system2", "system3", "system4", "system5")


def get_system(name: str | int) -> DynamicalSystem:
    """One system by name: system1..system5, also 1..5 or 'System 3'."""
    key = str(name).strip().lower().replace(" ", "").replace("_", "")
    if key.isdigit():
        key = f"system{key}"
    systems = make_systems()
    if key in ("system5a", "system5_a"):
        return system5_second_attractor()
    if key not in systems:
        raise KeyError(f"unknown system {name!r}; choose from {', '.join(SYSTEM_NAMES)}")
    return systems[key]


# --- measuring a learned model on a system -----------------------------------------------


def region_convergence(model, system: DynamicalSystem) -> tuple[float, np.ndarray, np.ndarray]:
    """Share of a boundary mesh of the system's region that the model brings to its target.

    Fixed-step RK4 at the system's dt for three times its demonstration duration; a start has
    converged when it ends within CONVERGED_TOL of the region's extent, in every dimension.
    Returns the fraction, the starts and their end points.
    """
    axes = [
        np.linspace(a, b, MESH_PER_DIM)
        for a, b in zip(system.region_lo, system.region_hi, strict=True)
    ]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, system.dim)
    inside = np.all((grid > system.region_lo) & (grid < system.region_hi), axis=1)
    starts = grid[~inside]
    steps = int(round(3 * system.duration / system.dt))
    with np.errstate(all="ignore"):
        path = model.rollout(starts, system.dt, steps)
    end = path[-1]
    dist = np.max(np.abs(end - system.target) / system.extent, axis=1)
    ok = np.isfinite(dist) & (dist < CONVERGED_TOL)
    return float(ok.mean()), starts, end


def noise_quality(
    system: DynamicalSystem,
    demos_clean: Sequence[Demonstration],
    demos_noisy: Sequence[Demonstration],
) -> dict:
    """How much the noise corrupts the data: velocity noise / signal, position deviation."""
    ratios, devs, diverged = [], [], 0
    for a, b in zip(demos_clean, demos_noisy, strict=True):
        if not np.all(np.isfinite(b.x)):
            diverged += 1
            continue
        f = system.f(b.x)
        ratios.append(
            np.median(
                np.linalg.norm(b.v - f, axis=1) / np.maximum(np.linalg.norm(f, axis=1), 1e-12)
            )
        )
        m = min(len(a.x), len(b.x))
        length = path_length(a.x)
        devs.append(np.sqrt(np.mean(np.sum((a.x[:m] - b.x[:m]) ** 2, axis=1))) / length)
    return {
        "velocity_noise_to_signal": float(np.median(ratios)) if ratios else float("nan"),
        "position_rms_deviation_over_length": float(np.mean(devs)) if devs else float("nan"),
        "diverged_demos": diverged,
    }
