"""`attractor bench lasa`: the LASA handwriting benchmark against SEDS and plain GMR.

Protocol (DESIGN, after the ds-opt evaluation scripts of the LPV-DS work; the splits, the
integration and the metrics are in shared.eval.lasa): per shape, demonstrations 1-4 train
and 5-7 test (Multi_Models: stratified), subsampled x2, 10 repetitions with different
seeds, K at most 15. Metrics, train and test: RMSE and e_dot of the learned velocity at the
demonstrations' points, DTWD (and SEA) between each demonstration and the reproduction
integrated (Euler, dt 0.01, up to 3000 steps) from its 20th sample; the fraction of
reproductions that converge; the training time.

Ours: `shared.ds.fit` (the Table III loop, its defaults, K <= 15). Plain GMR: the `gmr`
package's GMM (EM, K = 8, kmeans++ init, no stability constraint, one BLAS thread), fitted
in the same process on the same
splits; its reproductions integrate the GMR read out by `GMRDynamics` from gmr's fitted
parameters (cross-checked against `gmr.GMM.predict` on every shape, `gmr_predict_max_diff`).
SEDS: the reference figures in DESIGN (26 single shapes, same protocol), not rerun here.
"""

from __future__ import annotations

import argparse
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shared.bench.provenance import code_version, log, run_on, save_png
from shared.cli.parser import Help
from shared.cli.paths import check_files, check_folder
from shared.cli.values import integer
from shared.files import write_json

# SEDS on this protocol over the 26 single shapes (DESIGN), raw LASA units.
SEDS_REFERENCE = {
    "test": {"rmse": 6.34, "e_dot": 0.099, "dtwd": 3954.0},
    "train": {"rmse": 3.58, "e_dot": 0.066, "dtwd": 2782.0},
}
# Measured on this machine by the DESIGN authors (8 shapes), for the README's context.
DESIGN_MEASURED = {
    "LPV-DS": "test RMSE 6.07-6.44, e_dot 0.075-0.097, DTWD 3955-4633, 21-24/24 converged, 8-14 s",
    "SEDS port": "test RMSE 7.36, e_dot 0.121, DTWD 4123, 24/24 converged, 60 s",
    "plain GMR (sklearn K=8)": "test RMSE 4.53, e_dot 0.042, 5/24 converged",
}
QUICK_SHAPES = ("Angle", "Multi_Models_1")
PROTOCOL = "shared.eval.lasa"  # the owner of --repetitions' and --k-max's defaults
GMR_K = 8
MAX_RMSE_RATIO = 1.5  # issue 16: no shape's test RMSE above this times plain GMR's at our K


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("lasa", help="LASA handwriting benchmark against SEDS and plain GMR")
    p.add_argument("--quick", action="store_true", help=f"{', '.join(QUICK_SHAPES)}, 1 repetition")
    p.add_argument("--shapes", help=Help("comma-separated shape names", "all 30"))
    p.add_argument(
        "--repetitions",
        type=integer(ge=1),
        help=Help("seeds per shape, the protocol's (--quick: 1)", owner=f"{PROTOCOL}:REPETITIONS"),
    )
    p.add_argument(
        "--k-max",
        type=integer(),
        help=Help("largest K for our fit, the protocol's", owner=f"{PROTOCOL}:K_MAX"),
    )
    p.add_argument(
        "--fit-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="any FitOptions field for our fit, e.g. k_selection=segments",
    )
    p.add_argument("--no-gmr", action="store_true", help="skip the plain GMR baseline")
    p.add_argument(
        "--jobs",
        type=integer(ge=1),
        default=1,
        help="shapes run in this many processes at once, one BLAS thread each",
    )
    p.add_argument("--json", metavar="PATH", help="write the aggregated result as JSON")
    p.add_argument("--out-dir", default="out/lasa", help="per-shape JSON and figures")
    p.add_argument("--no-figure", action="store_true", help="skip the grid figure")
    p.set_defaults(handler=run)


@dataclass
class Reproductions:
    """What the grid figure draws of one method: its field and the reproductions of seed 0."""

    velocity: object
    train: list[np.ndarray]
    test: list[np.ndarray]


@dataclass
class ShapeResult:
    summary: dict  # what the shape's JSON holds
    train: list  # the demonstrations of the split
    test: list
    drawn: dict[str, Reproductions] = field(default_factory=dict)  # per method


# ---------------------------------------------------------------------------- methods
def fit_ours(train, options):
    from shared.ds import fit

    t0 = time.perf_counter()
    model = fit(train, options)
    seconds = time.perf_counter() - t0
    report = model.report_
    info = {
        "k": int(model.n_components),
        "passed": bool(getattr(report, "passed", True)),
        "failure": getattr(report, "failure", None),
    }
    return model.velocity, model.attractors_[0], seconds, info


def fit_gmr(train, seed: int, target: np.ndarray):
    from gmr import GMM
    from threadpoolctl import threadpool_limits

    from shared.ds.gmr import GMRDynamics

    X = np.concatenate([d.x for d in train])
    V = np.concatenate([d.velocities for d in train])
    t0 = time.perf_counter()
    # gmr's EM on 2000 x 4 data is 20-30x slower with two BLAS threads on this shared
    # 2-core machine (thread hand-offs dominate); one thread is the fair baseline.
    with threadpool_limits(1):
        gmm = GMM(n_components=GMR_K, random_state=seed)
        gmm.from_samples(np.hstack([X, V]), init_params="kmeans++", n_iter=100)
    seconds = time.perf_counter() - t0
    d = X.shape[1]
    dyn = GMRDynamics(gmm.priors, gmm.means, gmm.covariances)
    check = np.abs(dyn.velocity(X[::25]) - gmm.predict(np.arange(d), X[::25])).max()
    return dyn.velocity, target, seconds, {"k": GMR_K, "gmr_predict_max_diff": float(check)}


def fit_sklearn(train, seed: int, target: np.ndarray, k: int):
    """Plain GMR at our K: scikit-learn's GaussianMixture on (x, x_dot), no stability; the
    baseline issue 16 measures our accuracy against (same K, so only the constraints differ)."""
    from sklearn.mixture import GaussianMixture
    from threadpoolctl import threadpool_limits

    from shared.ds.gmr import GMRDynamics

    X = np.concatenate([d.x for d in train])
    V = np.concatenate([d.velocities for d in train])
    t0 = time.perf_counter()
    with threadpool_limits(1):  # OpenMP under contention distorts its timing badly
        gmm = GaussianMixture(n_components=k, covariance_type="full", random_state=seed)
        gmm.fit(np.hstack([X, V]))
    seconds = time.perf_counter() - t0
    dyn = GMRDynamics(gmm.weights_, gmm.means_, gmm.covariances_)
    return dyn.velocity, target, seconds, {"k": k}


# ---------------------------------------------------------------------------- one shape
def run_shape(name: str, repetitions: int, options, with_gmr: bool) -> ShapeResult:
    """Both methods on one shape, `repetitions` seeds each; ours with `options` (FitOptions)
    and the seed as random_state."""
    from shared.eval import lasa

    train, test = lasa.load_split(name)
    split = lasa.split_indices(name)
    target = np.mean([d.x[-1] for d in train], axis=0)
    methods = {"ours": [], "gmr": [], "sklearn": []}
    drawn = {}

    def our_k() -> int:
        runs = methods["ours"]
        if not runs or "k" not in runs[-1]:
            raise RuntimeError("our fit failed, so there is no K to compare at")
        return int(runs[-1]["k"])

    for rep in range(repetitions):
        seed = rep
        seeded = options.with_overrides({"random_state": seed})
        fitters = [("ours", lambda o=seeded: fit_ours(train, o))]
        if with_gmr:
            fitters.append(("gmr", lambda s=seed: fit_gmr(train, s, target)))
            # At the K our fit of this seed chose (known once it ran, hence the lookup).
            fitters.append(("sklearn", lambda s=seed: fit_sklearn(train, s, target, our_k())))
        for method, fitter in fitters:
            try:
                velocity, attractor, seconds, info = fitter()
            except Exception as error:  # a failed fit is a result, reported as such
                methods[method].append({"seed": seed, "error": f"{type(error).__name__}: {error}"})
                log(f"  {name} rep {rep} {method}: FAILED {error}")
                continue
            res_train, paths_train = lasa.evaluate(velocity, train, attractor)
            res_test, paths_test = lasa.evaluate(velocity, test, attractor)
            if rep == 0:
                drawn[method] = Reproductions(velocity, paths_train, paths_test)
            methods[method].append(
                {"seed": seed, "seconds": seconds, **info, "train": res_train, "test": res_test}
            )
            log(
                f"  {name} rep {rep} {method:4s}: {seconds:6.2f} s  K={info['k']:2d}  "
                f"test RMSE {res_test['rmse']:6.2f}  e_dot {res_test['e_dot']:.3f}  "
                f"DTWD {res_test['dtwd']:7.0f}  conv {res_test['converged']}/{res_test['n']}"
            )
    summary = {m: lasa.summarise(runs) for m, runs in methods.items() if runs}
    shape = {
        "shape": name,
        "multi_model": name in lasa.MULTI_SHAPES,
        "train_demos": [i + 1 for i in split[0]],
        "test_demos": [i + 1 for i in split[1]],
        "target": target.tolist(),
        "summary": summary,
        "runs": methods,
    }
    return ShapeResult(shape, train, test, drawn)


def run_shapes(names: list[str], repetitions: int, options, with_gmr: bool, jobs: int):
    """`run_shape` on each name, in order; with jobs > 1 in that many processes at once."""
    if jobs == 1:
        for i, name in enumerate(names):
            log(f"[{i + 1}/{len(names)}] {name}: {repetitions} repetition(s)")
            yield run_shape(name, repetitions, options, with_gmr)
        return
    log(f"{len(names)} shape(s) x {repetitions} repetition(s) in {jobs} processes")
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(jobs, mp_context=context, initializer=_one_blas_thread) as pool:
        n = len(names)
        yield from pool.map(run_shape, names, [repetitions] * n, [options] * n, [with_gmr] * n)


def _one_blas_thread() -> None:
    # Processes side by side on few cores: BLAS threads would only contend (see fit_gmr).
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)


# ---------------------------------------------------------------------------- output
def print_table(shapes: list[dict], aggregates: dict) -> None:
    head = (
        f"{'shape':18s} | {'ours: RMSE':>10s} {'e_dot':>6s} {'DTWD':>6s} {'conv':>6s}"
        f" {'fit s':>6s} {'K':>4s}"
        f" | {'GMR: RMSE':>9s} {'e_dot':>6s} {'DTWD':>6s} {'conv':>6s}"
        f" | {'at our K: RMSE':>14s} {'ours/it':>7s}"
    )
    print("LASA benchmark, test set (means over repetitions; conv = converged/total)")
    print(head)
    print("-" * len(head))
    for s in shapes:
        o, g = s["summary"].get("ours", {}), s["summary"].get("gmr", {})
        line = f"{s['shape']:18s} | "
        if "test" in o:
            t = o["test"]
            line += (
                f"{t['rmse']:10.2f} {t['e_dot']:6.3f} {t['dtwd']:6.0f} "
                f"{str(t['converged']) + '/' + str(t['n']):>6s} {o['seconds']:6.2f} {o['k']:4.1f}"
            )
        else:
            line += f"{'fit failed':>43s}"
        if "test" in g:
            t = g["test"]
            line += (
                f" | {t['rmse']:9.2f} {t['e_dot']:6.3f} {t['dtwd']:6.0f} "
                f"{str(t['converged']) + '/' + str(t['n']):>6s}"
            )
        ratio = rmse_ratio(s["summary"])
        if ratio is not None:
            skl = s["summary"]["sklearn"]["test"]["rmse"]
            line += f" | {skl:14.2f} {ratio:7.2f}"
        print(line)
    print()
    print(
        f"{'aggregate (mean over shapes)':34s} {'RMSE':>7s} {'e_dot':>7s} {'DTWD':>7s}"
        f" {'median':>7s} {'SEA':>8s} {'converged':>12s} {'fit s':>6s}"
    )
    for key, agg in aggregates.items():
        if agg is None:
            continue
        for part in ("test", "train"):
            a = agg[part]
            print(
                f"{key + ' (' + part + ')':34s} {a['rmse']:7.2f} {a['e_dot']:7.3f} "
                f"{a['dtwd']:7.0f} {a['dtwd_median']:7.0f} "
                f"{a['sea']:8.0f} {str(a['converged']) + '/' + str(a['n']):>12s} "
                f"{agg['seconds_mean']:6.2f}"
            )
    ratios = [r for r in (rmse_ratio(s["summary"]) for s in shapes) if r is not None]
    if ratios:
        over = sum(r > MAX_RMSE_RATIO for r in ratios)
        print(
            f"test RMSE ours / plain GMR at our K: worst {max(ratios):.2f},"
            f" {over} of {len(ratios)} shape(s) above {MAX_RMSE_RATIO}x"
        )
    for part in ("test", "train"):
        r = SEDS_REFERENCE[part]
        print(
            f"{'SEDS reference, 26 (' + part + ')':34s} {r['rmse']:7.2f} {r['e_dot']:7.3f} "
            f"{r['dtwd']:7.0f} {'-':>7s} {'-':>8s} {'-':>12s} {'-':>6s}"
        )


def rmse_ratio(summary: dict) -> float | None:
    """Our test RMSE over plain GMR's at our K on one shape (None without both)."""
    ours, skl = summary.get("ours", {}), summary.get("sklearn", {})
    if "test" not in ours or "test" not in skl:
        return None
    return ours["test"]["rmse"] / skl["test"]["rmse"]


def grid_figure(shapes: list[ShapeResult], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(shapes)
    cols = min(6, n)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.4 * cols, 2.4 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    for ax, s in zip(axes.ravel(), shapes, strict=False):
        ax.set_axis_on()
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(s.summary["shape"], fontsize=8)
        train, test = s.train, s.test
        allx = np.concatenate([d.x for d in train + test])
        lo, hi = allx.min(axis=0), allx.max(axis=0)
        pad = 0.15 * (hi - lo).max()
        lo, hi = lo - pad, hi + pad
        if "ours" in s.drawn:
            ours = s.drawn["ours"]
            velocity, ptrain, ptest = ours.velocity, ours.train, ours.test
            gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 40), np.linspace(lo[1], hi[1], 40))
            V = velocity(np.column_stack([gx.ravel(), gy.ravel()]))
            ax.streamplot(
                gx, gy, V[:, 0].reshape(gx.shape), V[:, 1].reshape(gx.shape),
                density=0.7, color="0.75", linewidth=0.5, arrowsize=0.5,
            )  # fmt: skip
            for p in ptrain + ptest:
                ax.plot(p[:, 0], p[:, 1], "r-", lw=1.0)
        for d in train:
            ax.plot(d.x[:, 0], d.x[:, 1], "k-", lw=0.8)
        for d in test:
            ax.plot(d.x[:, 0], d.x[:, 1], "b--", lw=0.8)
        ax.plot(*s.summary["target"], "k*", ms=5)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    if n > 1:
        fig.suptitle(
            "streamlines of our model (seed 0); training demos black, test demos blue dashed,"
            " reproductions red",
            fontsize=9,
        )
    fig.tight_layout()
    save_png(fig, path, dpi=60)


def run(args: argparse.Namespace) -> int:
    check_files(outputs={"--json": args.json})
    check_folder("--out-dir", args.out_dir)
    from shared.ds.options import FitOptions, OptionsError, parse_assignments
    from shared.eval import lasa

    if args.shapes:
        try:
            names = [lasa.resolve(n) for n in args.shapes.split(",") if n.strip()]
        except lasa.LasaError as error:
            log(f"error: {error}")
            return 2
    else:
        names = list(QUICK_SHAPES) if args.quick else list(lasa.SHAPES)
    repetitions = args.repetitions or (1 if args.quick else lasa.REPETITIONS)
    k_max = lasa.K_MAX if args.k_max is None else args.k_max
    try:
        options = FitOptions.from_dict({"k_max": k_max})
    except OptionsError as error:
        log(f"error: --k-max: {error}")
        return 2
    try:
        options = options.with_overrides(parse_assignments(args.fit_option))
    except OptionsError as error:
        log(f"error: --fit-option: {error}")
        return 2
    # At the start: the modules are imported from this state.
    version, ran_on = code_version(), run_on()
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    shapes = []
    for shape in run_shapes(names, repetitions, options, not args.no_gmr, args.jobs):
        shapes.append(shape)
        write_json(out_dir / f"{shape.summary['shape']}.json", shape.summary, newline=False)
    summaries = [s.summary for s in shapes]
    single = [s for s in summaries if s["shape"] in lasa.SINGLE_SHAPES]
    aggregates = {}
    labels = (("ours", "ours"), ("gmr", "plain GMR"), ("sklearn", "plain GMR at our K"))
    for method, label in labels:
        for subset, rows in (("single", single), ("all", summaries)):
            of_method = [r["summary"][method] for r in rows if method in r["summary"]]
            aggregates[f"{label}, {subset}"] = lasa.aggregate(of_method)
    wall = time.perf_counter() - t_start
    print_table(summaries, aggregates)
    print(f"\n{len(shapes)} shape(s) x {repetitions} repetition(s) in {wall:.0f} s")
    result = {
        "benchmark": "lasa",
        "protocol": {
            "train": "demonstrations 1-4 (Multi_Models: stratified by start)",
            "test": "demonstrations 5-7 (Multi_Models: stratified by start)",
            "subsample": lasa.SUBSAMPLE,
            "repetitions": repetitions,
            "k_max": k_max,
            "integration": f"Euler, dt {lasa.DT}, <= {lasa.MAX_STEPS} steps,"
            f" from sample {lasa.START_INDEX + 1}",
            "dtw_window": f"{lasa.DTW_WINDOW}, widened to the length difference",
            "converged_tol_mm": lasa.CONVERGED_TOL,
            "stop_tol_mm": lasa.STOP_TOL,
            "escape_box": f"{lasa.ESCAPE_FACTOR} x the largest data distance from the target",
            "gmr_k": GMR_K,
            "sklearn_k": "the K our fit chose, per seed",
            "fit_options": options.model_dump(mode="json"),
        },
        "aggregate": aggregates,
        "seds_reference": SEDS_REFERENCE,
        "design_measured_here": DESIGN_MEASURED,
        "wall_seconds": wall,
        "code_version": version,
        **ran_on,
        "shapes": summaries,
    }
    write_json(out_dir / "lasa.json", result, newline=False)
    if args.json:
        write_json(args.json, result, newline=False)
    if not args.no_figure:
        grid_figure(shapes, out_dir / "lasa_grid.png")
        log(f"figure: {out_dir / 'lasa_grid.png'}")
    failed = sum(a["failed_fits"] for a in aggregates.values() if a)
    return 1 if failed else 0
