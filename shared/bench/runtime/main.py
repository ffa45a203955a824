"""`attractor bench runtime`: the runtime's speed against baselines run side by side.

The learning core (`inference`, `training`): each figure a median over repeats, beside its
baseline measured in the same process on the same inputs, as times and as a ratio
(baseline / ours: above 1 is faster). What runs at 50 Hz (`loop`, `scaling`), through the
real services on a real Zenoh hub: see `shared.bench.runtime.loop`,
`shared.bench.runtime.tick_cost` and `shared.bench.runtime.scaling`. The bus and the trainer
(`bus`, `trainer`): `attractor bench bus` and `attractor bench trainer`, run from here.
`--json PATH` holds every section; `--png PATH` the scaling curves.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from shared.bench.provenance import log
from shared.bench.report import fmt
from shared.bench.spread import timings
from shared.cli.parser import Help
from shared.cli.paths import check_files
from shared.files import write_json

BUDGETS = {  # seconds, from the learning-core issue
    "velocity, one point": 20e-6,
    "velocity, batch of 1e5": 50e-3,
    "jacobian, batch of 1e5": 50e-3,
    "whole fit (Table III + region), one LASA shape": 2.0,
}


@dataclass
class Row:
    name: str
    ours_s: float
    baseline: str
    baseline_s: float
    budget_s: float | None
    training: bool = False  # EM and the fit (the JSON's `training`); else `inference`

    @property
    def ratio(self) -> float:
        return self.baseline_s / self.ours_s

    def line(self) -> str:
        budget = "" if self.budget_s is None else f"{fmt(self.budget_s):>9s}"
        verdict = (
            "" if self.budget_s is None else ("ok" if self.ours_s <= self.budget_s else "MISS")
        )
        return (
            f"{self.name:47s} {fmt(self.ours_s):>9s}  {self.baseline:40s}"
            f" {fmt(self.baseline_s):>9s}  {self.ratio:7.1f}x  {budget} {verdict}"
        )


def _default_robots() -> str:
    from shared.bench.runtime.plan import FULL_ROBOTS, QUICK_ROBOTS

    return f"{','.join(map(str, FULL_ROBOTS))}; --quick: {','.join(map(str, QUICK_ROBOTS))}"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "runtime", help="speed of the learning core, the 50 Hz loop, scaling, bus, trainer"
    )
    parser.add_argument(
        "--quick", action="store_true", help="fewer repeats, shorter runs (under a minute)"
    )
    parser.add_argument("--shape", default="Sshape", help="LASA shape for the fit timings")
    parser.add_argument(
        "--robots",
        metavar="N,N,...",
        help=Help("robot counts of the scaling runs", _default_robots),
    )
    parser.add_argument("--json", metavar="PATH", help="write the results as JSON")
    parser.add_argument("--png", metavar="PATH", help="write the scaling curves as PNG")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from shared.bench.runtime.plan import Plan, loop_and_scaling, print_tables

    check_files(outputs={"--json": args.json, "--png": args.png})
    try:
        plan = Plan.of(args.quick, args.robots)
    except ValueError as exc:
        log(f"error: {exc}")
        return 2
    repeats = 3 if args.quick else 7
    log(f"timing with {repeats} repeats (medians); shape {args.shape}")
    rows = runtime_rows(args.shape, repeats, log)
    print(
        f"{'measure':47s} {'ours':>9s}  {'baseline':40s} {'time':>9s}"
        f"  {'ratio':>8s}  {'budget':>9s}"
    )
    for row in rows:
        print(row.line())
    result = {
        "inference": [_row_dict(r) for r in rows if not r.training],
        "training": [_row_dict(r) for r in rows if r.training],
        **loop_and_scaling(plan, repeats, log),
    }
    print_tables(result)
    if args.png:
        from shared.bench.runtime.scaling import Point, plot

        points = [Point(**_point_fields(p)) for p in result["scaling"]["points"]]
        plot(points, Path(args.png), result["machine"]["description"])
    if args.json:
        write_json(args.json, result, newline=False)
    return 0


def _row_dict(row: Row) -> dict:
    out = {**asdict(row), "ratio": row.ratio}
    out.pop("training")
    return out


def _point_fields(point: dict) -> dict:
    return {k: v for k, v in point.items() if k not in ("holds_50hz", "missed_share")}


def runtime_rows(shape: str, repeats: int, say: Callable[[str], None]) -> list[Row]:
    from gmr import GMM
    from sklearn.mixture import GaussianMixture

    from shared.ds import FitOptions, fit
    from shared.ds.gmm import GaussianMixtureEM
    from shared.eval.lasa import load_split

    train, _ = load_split(shape)
    say("fitting the model that the read-out timings use")
    model = fit(train, FitOptions())
    dyn = model.dynamics_
    reference = GMM(len(model.weights_), model.weights_, model.means_, model.covariances_)
    naive = NaiveGMR(model.weights_, model.means_, model.covariances_)
    rng = np.random.default_rng(0)
    points = np.concatenate([d.x for d in train])
    batch = points[rng.integers(len(points), size=100_000)] + rng.normal(size=(100_000, 2))
    x = batch[0]
    d = model.dim
    rows = []

    say("velocity, one point")
    ours = _median(lambda: dyn.velocity(x), repeats, inner=2000)
    rows.append(
        Row(
            "velocity, one point",
            ours,
            "gmr 2.0 GMM.predict",
            _median(lambda: reference.predict(np.arange(d), x[None]), repeats, inner=20),
            BUDGETS["velocity, one point"],
        )
    )
    rows.append(
        Row(
            "velocity, one point",
            ours,
            "plain numpy (textbook formula)",
            _median(lambda: naive.velocity(x), repeats, inner=500),
            BUDGETS["velocity, one point"],
        )
    )

    say("velocity and Jacobian, batch of 1e5")
    ours = _median(lambda: dyn.velocity(batch), repeats)
    rows.append(
        Row(
            "velocity, batch of 1e5",
            ours,
            "gmr 2.0 GMM.predict",
            _median(lambda: reference.predict(np.arange(d), batch), max(1, repeats // 3)),
            BUDGETS["velocity, batch of 1e5"],
        )
    )
    ours_j = _median(lambda: dyn.jacobian(batch), repeats)
    fd = _median(lambda: _central_difference_jacobian(dyn.velocity, batch), max(1, repeats // 2))
    rows.append(
        Row(
            "jacobian, batch of 1e5",
            ours_j,
            "central differences of our f",
            fd,
            BUDGETS["jacobian, batch of 1e5"],
        )
    )

    say("EM at the chosen K against scikit-learn")
    k = model.n_components
    data = np.hstack(
        [np.concatenate([t.x for t in train]), np.concatenate([t.velocities for t in train])]
    )
    ours_em = _median(
        lambda: GaussianMixtureEM(k, tol=1e-3, reg_covar=1e-6, random_state=0).fit(data), repeats
    )
    sk_em = _median(
        lambda: GaussianMixture(k, tol=1e-3, reg_covar=1e-6, random_state=0).fit(data), repeats
    )
    rows.append(
        Row(
            f"EM, K={k}, {len(data)} samples",
            ours_em,
            "sklearn GaussianMixture (same K, tol)",
            sk_em,
            None,
            training=True,
        )
    )
    fixed = np.concatenate([model.attractors[0], np.zeros(d)])[None]
    ours_fixed = _median(
        lambda: GaussianMixtureEM(k, fixed_means=fixed, tol=1e-3, random_state=0).fit(data), repeats
    )
    rows.append(
        Row(
            f"EM with a fixed mean, K={k}",
            ours_fixed,
            "sklearn GaussianMixture (no fixed mean)",
            sk_em,
            None,
            training=True,
        )
    )

    say("whole fit (several repeats of the Table III loop)")
    fit_s = _median(lambda: fit(train, FitOptions()), max(1, repeats // 2))
    bic_s = _median(lambda: _bic_pipeline(data), max(1, repeats // 2))
    rows.append(
        Row(
            "whole fit (Table III + region), one LASA shape",
            fit_s,
            "sklearn GMM K=1..15 by BIC (no checks)",
            bic_s,
            BUDGETS["whole fit (Table III + region), one LASA shape"],
            training=True,
        )
    )
    return rows


class NaiveGMR:
    """The textbook GMR formula in plain numpy, recomputed at every call (the usual code)."""

    def __init__(self, weights, means, covariances):
        self.weights, self.means, self.covariances = weights, means, covariances
        self.d = means.shape[1] // 2

    def velocity(self, x: np.ndarray) -> np.ndarray:
        d = self.d
        h = np.empty(len(self.weights))
        local = np.empty((len(self.weights), d))
        for k, (pi, mu, S) in enumerate(
            zip(self.weights, self.means, self.covariances, strict=True)
        ):
            Sxx, diff = S[:d, :d], x - mu[:d]
            h[k] = (
                pi
                * np.exp(-0.5 * diff @ np.linalg.solve(Sxx, diff))
                / np.sqrt(np.linalg.det(2 * np.pi * Sxx))
            )
            local[k] = mu[d:] + S[d:, :d] @ np.linalg.solve(Sxx, diff)
        return h @ local / h.sum()


def _central_difference_jacobian(f, X, eps=1e-6):
    return np.stack(
        [(f(X + eps * e) - f(X - eps * e)) / (2 * eps) for e in np.eye(X.shape[1])], axis=2
    )


def _bic_pipeline(data: np.ndarray):
    from sklearn.mixture import GaussianMixture

    fits = [GaussianMixture(k, random_state=0).fit(data) for k in range(1, 16)]
    return min(fits, key=lambda g: g.bic(data))


def _median(fn: Callable[[], object], repeats: int, inner: int = 1) -> float:
    return float(np.median(timings(fn, repeats, inner)))
