"""`attractor bench systems`: the paper's Table IV on its theoretical Systems 1-5.

Per system (shared.eval.systems): 6 demonstrations (10 for System 5) started on the
region's boundary and integrated with the true dynamics; `shared.ds.fit` with the Table
III loop, given the demonstrations and the target, nothing else system-specific; then the
six metrics of Table IV's notes (shared.eval.table_iv) over R = 20 test trajectories from
uniform random starts in the region, each compared with the true trajectory from the same
start, sampled at the same times (the learned one by the model's RK4 at the system's dt).
`converged_fraction` is measured by us on a uniform mesh of the system's region boundary
(10 nodes a dimension) integrated with the learned model; the core's own verified region C
(its volume ratio and spurious attractors) comes from the model's training report.

With `--noise`, the same again on demonstrations corrupted by Table IV's note [1]
(xi_dot = f(xi) + sigma^2 gamma xi), scored against the clean true trajectories.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

QUICK_TESTS = 5
DEFAULT_SIGMA2 = 1.0  # see the README: the printed 20 swamps the signal
PRINTED_SIGMA2 = 20.0
MESH_PER_DIM = 10
CONVERGED_TOL = 1e-2  # of the region's extent, per dimension, at the end of the check


def _log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("systems", help="Table IV: the paper's theoretical Systems 1-5")
    p.add_argument("--noise", action="store_true", help="also learn from noisy demonstrations")
    p.add_argument(
        "--sigma2",
        type=float,
        default=DEFAULT_SIGMA2,
        help=f"noise variance of note [1] (default {DEFAULT_SIGMA2}; printed: {PRINTED_SIGMA2})",
    )
    p.add_argument("--json", metavar="PATH", help="write the result as JSON")
    p.add_argument(
        "--quick", action="store_true", help=f"{QUICK_TESTS} test trajectories, 1 EM seed per K"
    )
    p.add_argument("--systems", help="comma-separated names (default: system1,...,system5)")
    p.add_argument("--tests", type=int, default=20, help="R, test trajectories (default 20)")
    p.add_argument("--k-max", type=int, default=15, help="largest K for the fit (default 15)")
    p.add_argument(
        "--tracking-tolerance",
        type=float,
        default=None,
        help="FitOptions.tracking_tolerance (default: the core's)",
    )
    p.add_argument(
        "--fit-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="any other FitOptions field, e.g. background_prior=none or region.mesh_per_dim=12",
    )
    p.add_argument(
        "--subsample", type=int, default=1, help="keep every n-th demonstration sample (default 1)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of demonstrations and test starts")
    p.add_argument("--out-dir", default="out/systems", help="figures (PNG) go here")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(handler=run)


# ------------------------------------------------------------------------------ pieces
def fit_options(args: argparse.Namespace):
    """The options of every fit: the core's defaults, the bench's flags, then --fit-option."""
    from shared.ds.options import FitOptions, parse_assignments

    overrides = {"k_max": args.k_max, "random_state": args.seed}
    if args.tracking_tolerance is not None:
        overrides["tracking_tolerance"] = args.tracking_tolerance
    if args.quick:
        overrides["restarts"] = 1
    overrides.update(parse_assignments(getattr(args, "fit_option", []) or []))
    return FitOptions().with_overrides(overrides)


def region_convergence(model, system) -> tuple[float, np.ndarray, np.ndarray]:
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


def score(model, system, n_tests: int, seed: int) -> tuple[dict, list]:
    """Table IV metrics over n_tests random starts; also returns the paired trajectories."""
    from shared.eval.table_iv import table_iv_metrics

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


def noise_quality(system, demos_clean, demos_noisy) -> dict:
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
        length = np.sum(np.linalg.norm(np.diff(a.x, axis=0), axis=1))
        devs.append(np.sqrt(np.mean(np.sum((a.x[:m] - b.x[:m]) ** 2, axis=1))) / length)
    return {
        "velocity_noise_to_signal": float(np.median(ratios)) if ratios else float("nan"),
        "position_rms_deviation_over_length": float(np.mean(devs)) if devs else float("nan"),
        "diverged_demos": diverged,
    }


def subsampled(demos, step: int):
    """Every step-th sample of each demonstration, the last one always kept."""
    from shared.ds import Demonstration

    if step <= 1:
        return list(demos)
    out = []
    for d in demos:
        keep = np.unique(np.r_[np.arange(0, len(d.t), step), len(d.t) - 1])
        out.append(Demonstration(t=d.t[keep], x=d.x[keep], v=d.velocities[keep], label=d.label))
    return out


def learn_and_score(system, demos, args, label: str) -> dict:
    """Fit with the Table III loop and score; every failure is reported, never hidden."""
    from shared.ds import DemoError, fit

    demos = subsampled(demos, args.subsample)

    n_tests = QUICK_TESTS if args.quick else args.tests
    t0 = time.perf_counter()
    try:
        model = fit(
            demos,
            fit_options(args),
            targets=system.target[None],
            progress=lambda m: _log(f"  [{label}] {m}"),
        )
    except (DemoError, ValueError, np.linalg.LinAlgError) as error:
        _log(f"  [{label}] fit failed: {error}")
        return {"error": str(error), "fit_seconds": time.perf_counter() - t0}
    seconds = time.perf_counter() - t0
    report = model.report
    fraction, _, _ = region_convergence(model, system)
    metrics, pairs = score(model, system, n_tests, args.seed)
    return {
        "K": model.n_components,
        "passed": bool(report.passed),
        "failure": report.failure,
        "locally_stable": bool(report.locally_stable),
        "converged_fraction": fraction,
        "core_converged_fraction": float(report.converged_fraction),
        "region_volume_ratio": float(report.volume_ratio),
        "spurious_attractors": report.spurious_attractors,
        "metrics": metrics,
        "fit_seconds": seconds,
        "n_tests": n_tests,
        "core_region": report.regions[0] if report.regions else None,
        "_model": model,
        "_pairs": pairs,
    }


def run_system(system, args) -> dict:
    from shared.eval.table_iv import PAPER_TABLE_IV

    _log(
        f"{system.name}: {system.n_demos} demonstrations, region"
        f" {system.region_lo.tolist()} - {system.region_hi.tolist()}"
    )
    demos = system.demonstrations(random_state=args.seed)
    clean = learn_and_score(system, demos, args, system.name)
    paper = PAPER_TABLE_IV[system.name]
    entry = {
        "name": system.name,
        "dim": system.dim,
        "n_demos": len(demos),
        "region": [system.region_lo.tolist(), system.region_hi.tolist()],
        "paper_region": system.paper_region,
        "target": system.target.tolist(),
        "equilibria": [
            {
                "x": e.x.tolist(),
                "kind": e.kind,
                "eigenvalues": [[z.real, z.imag] for z in e.eigenvalues],
            }
            for e in system.equilibria
        ],
        **{k: v for k, v in clean.items() if not k.startswith("_")},
        "noisy": None,
        "paper": {"K": paper["K"], **paper["metrics"], "noisy": paper["noisy"]},
        "_clean": clean,
        "_demos": demos,
    }
    entry.setdefault("metrics", None)
    if args.noise:
        noisy_demos = system.demonstrations(random_state=args.seed, noise_sigma2=args.sigma2)
        quality = noise_quality(system, demos, noisy_demos)
        _log(f"  [{system.name} noisy] sigma^2={args.sigma2}: {quality}")
        finite = [d for d in noisy_demos if np.all(np.isfinite(d.x)) and np.all(np.isfinite(d.v))]
        noisy = learn_and_score(system, finite, args, f"{system.name} noisy")
        entry["noisy"] = {
            "sigma2": args.sigma2,
            "data": quality,
            "n_demos": len(finite),
            **{k: v for k, v in noisy.items() if not k.startswith("_")},
        }
        entry["_noisy"] = noisy
        entry["_noisy_demos"] = finite
    return entry


# ----------------------------------------------------------------------------- output
def _fmt(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "NO"
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}g}" if abs(value) >= 1e-3 or value == 0 else f"{value:.1e}"


def table(entries: list[dict]) -> str:
    from shared.eval.table_iv import METRIC_NAMES

    head = ["system", "run", "K", *METRIC_NAMES, "stable", "conv", "fit s"]
    rows = [head]
    for e in entries:
        runs = [("ours", e), ("paper", None)]
        if e.get("noisy") is not None:
            runs += [("ours noisy", e["noisy"]), ("paper noisy", "paper-noisy")]
        for label, run in runs:
            if run is None:
                p = e["paper"]
                rows.append(
                    [e["name"], label, str(p["K"]), *[_fmt(p[m]) for m in METRIC_NAMES], "", "", ""]
                )
            elif run == "paper-noisy":
                p = e["paper"]["noisy"]
                rows.append([e["name"], label, "", *[_fmt(p[m]) for m in METRIC_NAMES], "", "", ""])
            elif run.get("error") or run.get("metrics") is None:
                rows.append(
                    [
                        e["name"],
                        label,
                        "-",
                        *["-"] * len(METRIC_NAMES),
                        "-",
                        "-",
                        _fmt(run.get("fit_seconds")),
                    ]
                )
                rows[-1][3] = f"failed: {run.get('error', '?')[:60]}"
            else:
                m = run["metrics"]
                rows.append(
                    [
                        e["name"],
                        label,
                        str(run["K"]),
                        *[_fmt(m[k]) for k in METRIC_NAMES],
                        _fmt(run["locally_stable"]),
                        f"{run['converged_fraction']:.3f}",
                        f"{run['fit_seconds']:.1f}",
                    ]
                )
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def goal_check(entries: list[dict]) -> list[str]:
    """Where we fall short of the paper: K larger, or a metric worse."""
    from shared.eval.table_iv import METRIC_NAMES

    notes = []
    for e in entries:
        for label, run, paper in (
            ("clean", e, e["paper"]),
            ("noisy", e.get("noisy"), e["paper"]["noisy"]),
        ):
            if run is None or run.get("metrics") is None:
                continue
            if label == "clean" and run["K"] > paper["K"]:
                notes.append(f"{e['name']} {label}: K {run['K']} > paper {paper['K']}")
            worse = [
                f"{m} {run['metrics'][m]:.3g} vs {paper[m]:g}"
                for m in METRIC_NAMES
                if run["metrics"][m] > paper[m]
            ]
            if worse:
                notes.append(f"{e['name']} {label}: worse than the paper on " + ", ".join(worse))
    return notes


def _public(entry: dict) -> dict:
    return {k: v for k, v in entry.items() if not k.startswith("_")}


def run(args: argparse.Namespace) -> int:
    from shared.ds.options import OptionsError
    from shared.eval.systems import SYSTEM_NAMES, get_system

    try:
        fit_options(args)
    except OptionsError as error:  # before any fit: a typo must not cost a run
        _log(f"error: {error}")
        return 2
    started = time.perf_counter()
    names = [n.strip() for n in args.systems.split(",")] if args.systems else list(SYSTEM_NAMES)
    systems = [get_system(n) for n in names]
    entries = [run_system(s, args) for s in systems]
    print(table(entries))
    shortfalls = goal_check(entries)
    ok = all(
        e.get("metrics") is not None and e["locally_stable"] and e["converged_fraction"] == 1.0
        for e in entries
    )
    figures: list[str] = []
    if not args.no_figures:
        from bench.systems_figures import write_figures

        _log(f"figures -> {args.out_dir}")
        figures = write_figures(entries, args, Path(args.out_dir))
    seconds = time.perf_counter() - started
    print(
        f"\n{len(entries)} systems in {seconds:.1f}s;"
        f" every system stable with its region converged: {ok}"
    )
    for note in shortfalls:
        print(f"  short of the paper: {note}")
    if args.json:
        result = {
            "bench": "systems",
            "fit_options": fit_options(args).model_dump(mode="json"),
            "subsample": args.subsample,
            "quick": bool(args.quick),
            "seed": args.seed,
            "noise_sigma2": args.sigma2 if args.noise else None,
            "seconds": seconds,
            "all_stable_and_converged": ok,
            "short_of_paper": shortfalls,
            "figures": figures,
            "systems": [_public(e) for e in entries],
        }
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=1, default=_json_default))
        _log(f"wrote {args.json}")
    return 0 if ok else 1


def _json_default(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value)}")


def markdown_table(result: dict) -> str:
    """The Table IV comparison of a bench JSON result as a Markdown table (for the README)."""
    from shared.eval.table_iv import METRIC_NAMES

    head = ["System", "run", "K", *METRIC_NAMES, "stable", "C conv."]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def row(name, label, k, metrics, stable="", conv=""):
        cells = [name, label, k, *[_fmt(metrics[m]) for m in METRIC_NAMES], stable, conv]
        lines.append("| " + " | ".join(cells) + " |")

    for e in result["systems"]:
        p = e["paper"]
        if e.get("metrics"):
            row(
                e["name"],
                "ours",
                str(e["K"]),
                e["metrics"],
                _fmt(e["locally_stable"]),
                f"{e['converged_fraction']:.2f}",
            )
        row("", "paper", str(p["K"]), p)
        n = e.get("noisy")
        if n and n.get("metrics"):
            row(
                "",
                f"ours, noisy σ²={n['sigma2']:g}",
                str(n["K"]),
                n["metrics"],
                _fmt(n["locally_stable"]),
                f"{n['converged_fraction']:.2f}",
            )
            row("", "paper, noisy", "", p["noisy"])
    return "\n".join(lines)
