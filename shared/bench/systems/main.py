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
(xi_dot = f(xi) + sigma^2 gamma xi), scored against the clean true trajectories. Without
`--quick`, System 5 is also learned around both of its stable equilibria (Fig. 15).
The figures are drawn by bench/systems_figures.py from the results here.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from shared.bench.provenance import code_version, log, run_on
from shared.bench.systems.results import Fit, SystemRun, TwoAttractors
from shared.cli.parser import Help
from shared.cli.paths import check_files, check_folder
from shared.cli.values import integer, number
from shared.files import write_json

QUICK_TESTS = 5
DEFAULT_SIGMA2 = 1.0  # docs/learning.md: the printed 20 swamps the signal
PRINTED_SIGMA2 = 20.0
FIT = "shared.ds.options:FitOptions"  # the owner of --k-max's, --tracking-tolerance's
FIG15_K_MAX = 8
FIG15_TESTS = 8  # test starts per attractor


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("systems", help="Table IV: the paper's theoretical Systems 1-5")
    p.add_argument("--noise", action="store_true", help="also learn from noisy demonstrations")
    p.add_argument(
        "--sigma2",
        type=number(gt=0),
        default=DEFAULT_SIGMA2,
        help=f"noise variance of note [1] (the paper printed {PRINTED_SIGMA2:g})",
    )
    p.add_argument("--json", metavar="PATH", help="write the result as JSON")
    p.add_argument(
        "--quick", action="store_true", help=f"{QUICK_TESTS} test trajectories, 1 EM seed per K"
    )
    p.add_argument("--systems", help=Help("comma-separated names", "system1,...,system5"))
    p.add_argument("--tests", type=integer(ge=1), default=20, help="R, test trajectories")
    p.add_argument(
        "--k-max", type=integer(), help=Help("largest K for the fit", owner=f"{FIT}.k_max")
    )
    p.add_argument(
        "--tracking-tolerance",
        type=number(gt=0),
        help=Help("FitOptions.tracking_tolerance", owner=f"{FIT}.tracking_tolerance"),
    )
    p.add_argument(
        "--fit-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="any other FitOptions field, e.g. background_prior=none or region.mesh_per_dim=12",
    )
    p.add_argument(
        "--subsample",
        type=integer(ge=1),
        default=1,
        help="keep every n-th demonstration sample",
    )
    p.add_argument(
        "--seed", type=integer(ge=0), default=0, help="seed of demonstrations and test starts"
    )
    p.add_argument("--out-dir", default="out/systems", help="figures (PNG) go here")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(handler=run)


# ------------------------------------------------------------------------------ pieces
def fit_options(args: argparse.Namespace):
    """The options of every fit: the core's defaults, the bench's flags, then --fit-option."""
    from shared.ds.options import FitOptions, parse_assignments

    overrides = {"random_state": args.seed}
    if args.k_max is not None:
        overrides["k_max"] = args.k_max
    if args.tracking_tolerance is not None:
        overrides["tracking_tolerance"] = args.tracking_tolerance
    if args.quick:
        overrides["restarts"] = 1
    overrides.update(parse_assignments(args.fit_option))
    return FitOptions().with_overrides(overrides)


def _fit(demos, options, targets: np.ndarray, subsample: int, label: str):
    """The Table III fit of a bench run: the model and its seconds, or the error's text."""
    from shared.ds import DemoError, fit
    from shared.ds.demos import subsample as every

    t0 = time.perf_counter()
    try:
        model = fit(
            [every(d, subsample) for d in demos],
            options,
            targets=targets,
            progress=lambda m: log(f"  [{label}] {m}"),
        )
    except (DemoError, ValueError, np.linalg.LinAlgError) as error:
        log(f"  [{label}] fit failed: {error}")
        return str(error), time.perf_counter() - t0
    return model, time.perf_counter() - t0


def learn_and_score(system, demos, options, args, label: str) -> Fit:
    """Fit with the Table III loop and score; every failure is reported, never hidden."""
    from shared.eval.systems import region_convergence
    from shared.eval.table_iv import score

    n_tests = QUICK_TESTS if args.quick else args.tests
    model, seconds = _fit(demos, options, system.target[None], args.subsample, label)
    if isinstance(model, str):
        return Fit({"error": model, "fit_seconds": seconds}, demos)
    report = model.report
    fraction, _, _ = region_convergence(model, system)
    metrics, pairs = score(model, system, n_tests, args.seed)
    summary = {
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
    }
    return Fit(summary, demos, model, pairs)


def run_system(system, options, args) -> SystemRun:
    from shared.eval.systems import noise_quality
    from shared.eval.table_iv import PAPER_TABLE_IV

    log(
        f"{system.name}: {system.n_demos} demonstrations, region"
        f" {system.region_lo.tolist()} - {system.region_hi.tolist()}"
    )
    demos = system.demonstrations(random_state=args.seed)
    clean = learn_and_score(system, demos, options, args, system.name)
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
        **clean.summary,
        "noisy": None,
        "paper": {"K": paper["K"], **paper["metrics"], "noisy": paper["noisy"]},
    }
    entry.setdefault("metrics", None)
    result = SystemRun(system, entry, clean)
    if args.noise:
        noisy_demos = system.demonstrations(random_state=args.seed, noise_sigma2=args.sigma2)
        quality = noise_quality(system, demos, noisy_demos)
        log(f"  [{system.name} noisy] sigma^2={args.sigma2}: {quality}")
        finite = [d for d in noisy_demos if np.all(np.isfinite(d.x)) and np.all(np.isfinite(d.v))]
        result.noisy = learn_and_score(system, finite, options, args, f"{system.name} noisy")
        entry["noisy"] = {
            "sigma2": args.sigma2,
            "data": quality,
            "n_demos": len(finite),
            **result.noisy.summary,
        }
    return result


def two_attractors(options, args: argparse.Namespace) -> TwoAttractors:
    """Fig. 15: demonstrations near both stable equilibria of System 5, one model.

    Bounded so that the whole bench stays within its time budget: one EM seed per K and
    K <= FIG15_K_MAX; when no model passes, the result shows the best one and says so.
    """
    from shared.eval.systems import get_system, system5_second_attractor

    sys_b, sys_a = get_system("system5"), system5_second_attractor()
    demos = sys_b.demonstrations(random_state=args.seed) + sys_a.demonstrations(
        random_state=args.seed
    )
    targets = np.stack([sys_b.target, sys_a.target])
    options = options.with_overrides({"restarts": 1, "k_max": min(options.k_max, FIG15_K_MAX)})
    model, _ = _fit(demos, options, targets, args.subsample, "fig15")
    if isinstance(model, str):
        return TwoAttractors({"error": model}, (sys_b, sys_a), demos)
    report = model.report
    summary = {
        "K": model.n_components,
        "passed": bool(report.passed),
        "failure": report.failure,
        "locally_stable": bool(report.locally_stable),
        "converged_fraction": float(report.converged_fraction),
        "fit_seconds": float(report.seconds),
        "options": {"restarts": options.restarts, "k_max": options.k_max},
    }
    result = TwoAttractors(summary, (sys_b, sys_a), demos, model)
    rng = np.random.default_rng([args.seed, 15])
    for k, system in enumerate(result.systems):
        starts = system.random_starts(FIG15_TESTS, rng)
        steps = int(round(system.duration / system.dt))
        learned = model.rollout(starts, system.dt, steps)
        true = system.integrate(starts, steps=steps)[0]
        reached = np.linalg.norm(learned[-1][:, None] - targets[None], axis=2).argmin(axis=1)
        summary[f"tests_reaching_own_attractor_{system.name}"] = float(np.mean(reached == k))
        result.tests.append((learned, true))
    return result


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


def run(args: argparse.Namespace) -> int:
    check_files(outputs={"--json": args.json})
    if not args.no_figures:
        check_folder("--out-dir", args.out_dir)
    from shared.ds.options import OptionsError
    from shared.eval.systems import SYSTEM_NAMES, get_system

    try:
        options = fit_options(args)
    except OptionsError as error:  # before any fit: a typo must not cost a run
        log(f"error: {error}")
        return 2
    # At the start: the modules are imported from this state.
    version, ran_on = code_version(), run_on()
    started = time.perf_counter()
    names = [n.strip() for n in args.systems.split(",")] if args.systems else list(SYSTEM_NAMES)
    runs = [run_system(get_system(n), options, args) for n in names]
    fig15 = None
    for system_run in runs:
        if system_run.system.name != "system5":
            continue
        if args.quick:
            system_run.entry["two_attractors"] = {"skipped": "--quick"}
        else:
            fig15 = two_attractors(options, args)
            system_run.entry["two_attractors"] = fig15.summary
    entries = [r.entry for r in runs]
    print(table(entries))
    shortfalls = goal_check(entries)
    ok = all(
        e.get("metrics") is not None and e["locally_stable"] and e["converged_fraction"] == 1.0
        for e in entries
    )
    figures: list[str] = []
    if not args.no_figures:
        from shared.bench.systems.figures import write_figures

        log(f"figures -> {args.out_dir}")
        figures = write_figures(runs, fig15, Path(args.out_dir))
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
            "code_version": version,
            **ran_on,
            "fit_options": options.model_dump(mode="json"),
            "subsample": args.subsample,
            "quick": bool(args.quick),
            "seed": args.seed,
            "noise_sigma2": args.sigma2 if args.noise else None,
            "seconds": seconds,
            "all_stable_and_converged": ok,
            "short_of_paper": shortfalls,
            "figures": figures,
            "systems": entries,
        }
        write_json(args.json, result, default=_json_default, newline=False)
        log(f"wrote {args.json}")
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
