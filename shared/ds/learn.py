"""The Table III training loop: K from k_min upward until the model passes every check.

1. Group the demonstrations by attractor; add synthetic data around each target.
2. For K = k_min, k_min + 1, ...: fit the GMM with one fixed component per attractor,
   centred on (x*, 0); up to `restarts` fits per K, each with a new seed and more
   synthetic data (Table III, row 8).
3. Reject a fit when an attractor is not locally stable (paper's condition and Jacobian),
   or when the region C fails: every demonstration's start and every mesh start must
   reach its own attractor, and no spurious attractor may lie among the data.
4. The first fit that passes is accepted, as in the paper. It is often too coarse to
   follow the motion, so, unless `select_k` is off, the loop goes on to the K that
   held-out demonstrations support (see selection.py) and returns the last fit accepted
   on the way.
5. If no fit passes, the best one is returned with the reason it failed.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.cluster.hierarchy import fclusterdata

from shared.ds.background import add_background
from shared.ds.demos import DemoError, Demonstration, respace, stack, trim_rest, validate
from shared.ds.equilibria import spurious_attractors
from shared.ds.gmm import table_iii_em
from shared.ds.gmr import GMRDynamics
from shared.ds.options import FitOptions, RegionOptions
from shared.ds.region import verify_region
from shared.ds.report import Attempt, TrainingReport
from shared.ds.selection import held_out_k
from shared.ds.stability import check_attractor
from shared.ds.synthetic import rotate_around_target
from shared.ds.tracking import path_deviation

Progress = Callable[[str], None]
AttemptHook = Callable[[Attempt], None]  # told of each attempt and its verdict, as it is made
Mixture = tuple[np.ndarray, np.ndarray, np.ndarray]  # weights, means, covariances


@dataclass
class TrainedMixture:
    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    attractors: np.ndarray  # (m, d)
    attractor_components: list[int]
    background_components: list[int]
    groups: list[int]  # attractor index of each demonstration
    report: TrainingReport


def group_by_attractor(
    demos: Sequence[Demonstration],
    options: FitOptions,
    targets: np.ndarray | None = None,
    labels: Sequence[int] | None = None,
) -> tuple[np.ndarray, list[int]]:
    """The attractors (m, d) and each demonstration's attractor index."""
    ends = np.array([demo.x[-1] for demo in demos])
    X, _ = stack(demos)
    extent = float(np.ptp(X, axis=0).max())
    if labels is not None:
        if len(labels) != len(demos):
            raise DemoError(f"{len(labels)} attractor labels for {len(demos)} demonstrations")
        names = sorted(set(labels))
        groups = [names.index(label) for label in labels]
    elif targets is not None:
        targets = np.atleast_2d(np.asarray(targets, dtype=float))
        if targets.shape[1] != X.shape[1]:
            raise DemoError(f"the target has dimension {targets.shape[1]}, the data {X.shape[1]}")
        groups = np.linalg.norm(ends[:, None] - targets[None], axis=2).argmin(axis=1).tolist()
        return targets, groups
    elif options.multi_attractor and len(demos) > 1:
        found = fclusterdata(ends, t=options.end_spread * extent, criterion="distance")
        names = sorted(set(found.tolist()))
        groups = [names.index(label) for label in found.tolist()]
    else:
        groups = [0] * len(demos)
        _check_single_target(ends, extent, options.end_spread)
    attractors = np.array(
        [ends[np.array(groups) == g].mean(axis=0) for g in range(max(groups) + 1)]
    )
    return attractors, groups


def _check_single_target(ends: np.ndarray, extent: float, spread: float) -> None:
    gaps = np.linalg.norm(ends[:, None] - ends[None], axis=2)
    i, j = np.unravel_index(gaps.argmax(), gaps.shape)
    if gaps[i, j] > spread * extent:
        raise DemoError(
            f"demonstrations {i} and {j} end {gaps[i, j]:.4g} apart ({gaps[i, j] / extent:.0%}"
            f" of the data's extent): several attractors? Give a target, label the"
            f" demonstrations, or fit with multi_attractor (--multi-attractor)"
        )


@dataclass
class _Checks:
    """The data every attempt is fitted to and checked against, and the scales of the checks."""

    demos: list[Demonstration]
    groups: list[int]
    attractors: np.ndarray
    options: FitOptions
    rng: np.random.Generator
    fixed: np.ndarray = field(init=False)  # the attractor components' means (x*, 0)
    extent: float = field(init=False)  # the data's largest extent
    samples: np.ndarray = field(init=False)  # every demonstrated position, stacked
    extent_per_dim: np.ndarray = field(init=False)
    typical_speed: float = field(init=False)  # median demonstrated speed
    top_speed: float = field(init=False)  # largest demonstrated speed
    dt_max: float = field(init=False)  # region integration step: 1/50 of a demonstration

    def __post_init__(self) -> None:
        X, V = stack(self.demos)
        self.samples = X
        self.fixed = np.hstack([self.attractors, np.zeros_like(self.attractors)])
        self.extent_per_dim = np.ptp(X, axis=0)
        self.extent = float(self.extent_per_dim.max())
        self.typical_speed = float(np.median(np.linalg.norm(V, axis=1)))
        self.top_speed = float(np.linalg.norm(V, axis=1).max())
        self.dt_max = float(np.median([d.t[-1] - d.t[0] for d in self.demos])) / 50.0

    def training_data(
        self, demos: list[Demonstration], groups: list[int], radius: float, spacing: float = 0.0
    ) -> tuple[np.ndarray, int]:
        """Joint (x, x_dot) samples of the demonstrations, respaced along their paths by
        `spacing` (demos.respace), plus synthetic ones around each attractor (within
        `radius` of the data's extent), and how many are synthetic.

        The held-out K is chosen on the samples as given (spacing 0): respaced, Table IV's
        clean System 2 asked for K = 7 against the paper's 2. The synthetic data always come
        from the samples as given (they crowd near the target, where the copies are made).
        """
        X, V = stack([respace(d, spacing) for d in demos])
        radius = radius * float(np.ptp(X, axis=0).max())
        copies = self.options.synthetic_copies
        extra_X, extra_V = [], []
        for i, target in enumerate(self.attractors):
            Xi, Vi = stack([d for d, g in zip(demos, groups, strict=True) if g == i])
            new_X, new_V = rotate_around_target(Xi, Vi, target, radius, copies, self.rng)
            extra_X.append(new_X)
            extra_V.append(new_V)
        X_all = np.concatenate([X, *extra_X])
        V_all = np.concatenate([V, *extra_V])
        return np.hstack([X_all, V_all]), len(X_all) - len(X)

    def attempt(self, mixture: Mixture, k: int, quick_look: bool = False, **fields) -> Attempt:
        """The checked attempt of one mixture with K learned components; `quick_look`: C is
        verified as first drawn, without shrinking it."""
        m = len(self.attractors)
        dynamics = GMRDynamics(*mixture, confidence_components=np.arange(k))
        stability = [check_attractor(dynamics, a, k - m + i) for i, a in enumerate(self.attractors)]
        attempt = Attempt(k=k, seconds=0.0, stability=[s.to_dict() for s in stability], **fields)
        attempt.failure = self._failure(dynamics, attempt, quick_look)
        attempt.passed = attempt.failure is None
        return attempt

    def _speed_near_data(self, dynamics: GMRDynamics) -> float:
        """The largest speed of the flow a little off the demonstrations (5 % of the extent):
        where a thin, steep component extrapolates (LASA Angle, seeds 5 and 7: 10x the
        fastest demonstration, 4-5 mm off the training paths)."""
        X = self.samples
        # Its own fixed draw: the check does not shift the seeds of the fits that follow.
        rng = np.random.default_rng(17)
        near = X + rng.normal(scale=0.05 * self.extent, size=X.shape)
        return float(np.linalg.norm(dynamics.velocity(near), axis=1).max())

    def _spurious_among_data(self, dynamics: GMRDynamics, regions: list[dict]):
        """A stable equilibrium, not an attractor, among a region's data (its box), or None.

        Only among the data: in all of C, LASA lost more than it gained (16 of 30 shapes
        changed, test RMSE 4.63 -> 4.66, a Snake reproduction no longer converged).
        """
        X = self.samples
        tolerance = self.options.region.convergence_tolerance * self.extent
        found = spurious_attractors(dynamics, X, self.attractors, tolerance, self.typical_speed)
        for point in found:
            for region in regions:
                if np.all((region["data_lower"] <= point) & (point <= region["data_upper"])):
                    return point
        return None

    def _region_options(self, quick_look: bool) -> RegionOptions:
        region = self.options.region
        return region.model_copy(update={"max_shrinks": 0}) if quick_look else region

    def _failure(self, dynamics: GMRDynamics, attempt: Attempt, quick_look: bool) -> str | None:
        """Fill in the attempt's diagnostics; return why it fails, or None."""
        unstable = [i for i, s in enumerate(attempt.stability) if not s["locally_stable"]]
        if unstable:
            return f"attractor {unstable[0]} is not locally stable"
        speed = self._speed_near_data(dynamics)
        limit = self.options.speed_limit
        if limit is not None and speed > limit * self.top_speed:
            return (
                f"a steep component: speed {speed:.4g} near the data, {speed / self.top_speed:.1f}x"
                f" the fastest demonstrated (limit {limit:g}x)"
            )
        if not self.options.check_region:
            return None
        for i in range(len(self.attractors)):
            mine = [d for d, g in zip(self.demos, self.groups, strict=True) if g == i]
            region = verify_region(
                dynamics.velocity,
                self.attractors,
                i,
                np.concatenate([d.x for d in mine]),
                np.array([d.x[0] for d in mine]),
                self.typical_speed,
                self.dt_max,
                self._region_options(quick_look),
                self.rng,
            )
            attempt.regions.append(region.to_dict())
            if not region.passed:
                return f"region of attractor {i}: {region.failure}"
        spurious = None
        if self.options.spurious_check:
            spurious = self._spurious_among_data(dynamics, attempt.regions)
        if spurious is not None:
            near = np.round(spurious, 4).tolist()
            return f"a stable spurious attractor near {near} lies among the data (Newton)"
        # "C holds every training trajectory": the reproductions follow the paths too.
        deviation = path_deviation(dynamics.velocity, self.demos, self.extent)
        attempt.path_deviation = deviation.along.tolist()
        limit = self.options.detour_tolerance
        if limit is not None:
            attempt.path_detour = deviation.detour.tolist()
        tolerance = self.options.tracking_tolerance
        if tolerance is not None and attempt.mean_path_deviation > tolerance:
            attempt.off_path = True
            return (
                f"reproductions stray {attempt.mean_path_deviation:.1%} of the extent from the"
                f" demonstrations (tolerance {tolerance:.0%})"
            )
        if limit is not None and attempt.mean_path_detour > limit:
            attempt.off_path = attempt.detour = True
            return (
                f"reproductions detour {attempt.mean_path_detour:.1%} of the extent from the"
                f" demonstrations (tolerance {limit:.1%})"
            )
        return None


@dataclass
class Candidate:
    """A checked attempt with its mixture: what the loop may end up returning."""

    attempt: Attempt
    mixture: Mixture
    n_samples: int  # the samples its EM was fitted to

    @property
    def score(self) -> tuple:
        """Orders failed attempts by how far they got: stable, share of C converged, on path
        (either way: along the demonstrations, and without a detour)."""
        attempt = self.attempt
        stable = all(s["locally_stable"] for s in attempt.stability)
        fraction = min((r["converged_fraction"] for r in attempt.regions), default=0.0)
        off_path = max(attempt.mean_path_deviation, attempt.mean_path_detour)
        return (attempt.passed, stable, fraction, -off_path)


@dataclass
class _Search:
    """The K loop of Table III: every attempt, and the candidates worth returning."""

    checks: _Checks
    say: Progress
    on_attempt: AttemptHook | None = None
    attempts: list[Attempt] = field(default_factory=list)
    best: Candidate | None = None  # the one that got furthest, if none passes
    accepted: Candidate | None = None  # the last that passed every check
    fallback: Candidate | None = None  # stable, region verified, off the paths: the closest
    needs_far_field: bool = False  # once C failed without the far field, later fits use it
    detoured: bool = False  # some fit passed every check but the detour's

    def run(self, k_range: range, k_target: int | None) -> None:
        restarts = self.checks.options.restarts
        for k in k_range:
            at_target = k_target is None or k >= k_target
            # Past the first accepted fit a failure on the way costs nothing: one try per K
            # is enough there. The K held-out data supports gets every restart: measured on
            # LASA, a single try failed there on 6 of 16 fits, which then kept a coarser K.
            # A fit refused only for its detour counts as reached here, so that the Ks after
            # it draw what they would have drawn without the detour check.
            reached = self.accepted is not None or self.detoured
            for restart in range(restarts if not reached or at_target else 1):
                last = self._fit(k, restart)
                if last.attempt.passed or last.attempt.off_path:
                    break  # more synthetic data does not bring a fit onto the paths
            if last.attempt.passed:
                self.accepted = last
            # Stop at the K held-out data supports even if it failed: beyond it lies overfitting.
            if self.accepted is not None and at_target:
                break

    def _fit(self, k: int, restart: int) -> Candidate:
        """One EM fit at K, then its far-field variants until one settles it; the last tried."""
        checks, options = self.checks, self.checks.options
        t0 = time.perf_counter()
        seed = int(checks.rng.integers(2**31 - 1))
        # Table III, row 8: when a fit fails, retrain with more data around the target.
        radius = options.synthetic_radius * (1 + restart)
        spacing = options.path_spacing
        data, n_synthetic = checks.training_data(checks.demos, checks.groups, radius, spacing)
        em = table_iii_em(options, k, checks.fixed, seed).fit(data)
        m = len(checks.attractors)
        for background, quick_look in _background_variants(options, self.needs_far_field):
            mixture = _with_background(em, k, m, checks.extent_per_dim, options, background)
            attempt = checks.attempt(
                mixture,
                k,
                quick_look,
                restart=restart,
                seed=seed,
                log_likelihood=float(em.lower_bound_),
                em_iterations=int(em.n_iter_),
                synthetic_radius=radius,
                n_synthetic=n_synthetic,
                background=background,
            )
            attempt.seconds = time.perf_counter() - t0
            candidate = self._record(Candidate(attempt, mixture, len(data)))
            if attempt.off_path or attempt.passed or not attempt.regions:
                break  # settled, or unstable: the far field cannot help
            if background and not _sent_to_another_attractor(attempt):
                break  # the far field did not misroute starts: no reason to drop it again
            self.needs_far_field = True
        return candidate

    def _record(self, candidate: Candidate) -> Candidate:
        self.attempts.append(candidate.attempt)
        self.detoured |= candidate.attempt.detour
        self.say(candidate.attempt.summary())
        if self.on_attempt is not None:
            self.on_attempt(candidate.attempt)
        if self.best is None or candidate.score > self.best.score:
            self.best = candidate
        if candidate.attempt.off_path and (
            self.fallback is None or candidate.score > self.fallback.score
        ):
            self.fallback = candidate
        return candidate


def train(
    demos: Sequence[Demonstration],
    options: FitOptions,
    targets: np.ndarray | None = None,
    labels: Sequence[int] | None = None,
    progress: Progress | None = None,
    on_attempt: AttemptHook | None = None,
) -> TrainedMixture:
    """Run the Table III loop; see the module docstring."""
    started = time.perf_counter()
    demos = validate(demos)
    if options.rest_speed is not None:
        demos = [trim_rest(d, options.rest_speed, options.rest_share) for d in demos]
    say = progress or (lambda message: None)
    attractors, groups = group_by_attractor(demos, options, targets, labels)
    rng = np.random.default_rng(options.random_state)
    checks = _Checks(demos, groups, attractors, options, rng)
    m = len(attractors)
    say(f"{len(demos)} demonstrations, {m} attractor(s), {sum(len(d.t) for d in demos)} samples")
    k_range = range(max(options.k_min, m + 1), options.k_max + 1)
    if not k_range:
        raise DemoError(f"{m} attractors need K above {m}, but k_max is {options.k_max}")
    k_target, held_out = _held_out_k(checks, k_range, say)
    search = _Search(checks, say, on_attempt)
    search.run(k_range, k_target)

    chosen = search.accepted or search.fallback or search.best
    attempt = chosen.attempt
    warning = None
    if search.accepted is None and search.fallback is not None:
        warning = f"no K met the path tolerance; kept the closest: {attempt.failure}"
    report = TrainingReport(
        passed=attempt.passed or attempt.off_path,
        warning=warning,
        k=attempt.k,
        seconds=time.perf_counter() - started,
        stability=attempt.stability,
        regions=attempt.regions,
        attempts=search.attempts,
        failure=None if attempt.off_path else attempt.failure,
        n_samples=chosen.n_samples,
        n_synthetic=attempt.n_synthetic,
        k_target=k_target,
        held_out_error={str(k): e for k, e in held_out.items()},
    )
    say(
        f"chose K={report.k} after {len(search.attempts)} attempts"
        if report.passed
        else f"no K passed: {report.failure}"
    )
    k = attempt.k
    background = list(range(k, len(chosen.mixture[0])))
    return TrainedMixture(
        *chosen.mixture, attractors, list(range(k - m, k)), background, groups, report
    )


def _held_out_k(checks: _Checks, k_range: range, say: Progress) -> tuple[int | None, dict]:
    """The K held-out demonstrations support (selection.py), unless select_k is off."""
    if not checks.options.select_k:
        return None, {}

    def data_of(subset: list[Demonstration], sub_groups: list[int]) -> np.ndarray:
        return checks.training_data(subset, sub_groups, checks.options.synthetic_radius)[0]

    k_target, errors = held_out_k(
        checks.demos, checks.groups, k_range, data_of, checks.fixed, checks.options, checks.rng
    )
    if k_target is not None:
        say(f"held-out demonstrations support K={k_target}")
    return k_target, errors


def _background_variants(options: FitOptions, needed: bool) -> tuple[tuple[bool, bool], ...]:
    """(with the far-field component, only a quick look at C) in the order to try.

    Without the far field, a C that needs shrinking is usually better served by it: one
    look first, then the full search with the far field. Where the far field sent starts
    to another attractor, the full search without it comes last (`_Search._fit`): with two
    attractors the far field can pull starts into the other basin (Fig. 15 at K = 8: 70 %
    of C converged with it, 100 % without it after shrinking).
    """
    if options.background_prior is None or options.background == "never":
        return ((False, False),)
    if options.background == "always":
        return ((True, False),)
    if needed:
        return ((True, False), (False, False))
    return ((False, True), (True, False), (False, False))


def _sent_to_another_attractor(attempt: Attempt) -> bool:
    """Whether some of C's starts reached another of the model's attractors."""
    return any(region["counts"].get("other_attractor", 0) for region in attempt.regions)


def _with_background(em, k: int, m: int, extent: np.ndarray, options, background: bool):
    """The fitted mixture, plus one far-field component per attractor (see background.py)."""
    if not background:
        return em.weights_, em.means_, em.covariances_
    A = GMRDynamics(em.weights_, em.means_, em.covariances_).A
    return add_background(
        em.weights_,
        em.means_,
        em.covariances_,
        list(range(k - m, k)),
        A,
        extent,
        options.background_prior,
        options.background_scale,
    )
