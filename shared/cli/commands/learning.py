"""`attractor fit | rollout | plot | examples`: the learning core from the command line.

Each handler checks its files first (`cli.paths.check_files`), so that bad paths are
refused before any work, and writes every output atomically once the work is done.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from shared.cli.parser import Help, given
from shared.cli.paths import UsageError, check_files, write_json
from shared.cli.values import integer, number, vector
from shared.files import write_atomically

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
MAX_STEPS = 10**8  # a trajectory CSV of ~10 GB; more is surely a typo
ROLLOUT_CHUNK = 20_000  # steps integrated (and written) at a time
PROGRESS_EVERY_S = 2.0
FIT = "shared.ds.options:FitOptions"  # the owners of the fit flags' defaults
REGION = "shared.ds.options:RegionOptions"


def register(subparsers: argparse._SubParsersAction) -> None:
    fit = subparsers.add_parser("fit", help="learn a stable DS from demonstrations (CSV)")
    fit.add_argument("demos", help="CSV with header demo,t,x1,...,xd[,v1,...,vd]")
    fit.add_argument("--out", required=True, help="model file to write (JSON)")
    # Option flags default to None: the options model fills in its own defaults and
    # checks the ranges (k_min <= k_max, mesh >= 2, ...) before any work.
    fit.add_argument(
        "--k-max", type=integer(), help=Help("largest K the loop tries", owner=f"{FIT}.k_max")
    )
    fit.add_argument(
        "--k-min", type=integer(), help=Help("K the loop starts from", owner=f"{FIT}.k_min")
    )
    fit.add_argument(
        "--restarts",
        type=integer(),
        help=Help("fits per K before K + 1", owner=f"{FIT}.restarts"),
    )
    fit.add_argument(
        "--seed", type=integer(), help=Help("random_state", owner=f"{FIT}.random_state")
    )
    fit.add_argument(
        "--target",
        type=vector,
        help=Help("X1,...,Xd: the attractor", "the demonstrations' mean end point"),
    )
    fit.add_argument(
        "--multi-attractor", action="store_true", help="one attractor per group of end points"
    )
    fit.add_argument("--no-region", action="store_true", help="skip the region-of-C check")
    fit.add_argument(
        "--mesh",
        type=integer(),
        help=Help("region mesh nodes per dimension", owner=f"{REGION}.mesh_per_dim"),
    )
    fit.add_argument(
        "--region-interior", action="store_true", help="also start from C's interior nodes"
    )
    fit.add_argument(
        "--keep-failed",
        action="store_true",
        help="write the best model even when no K passed every check",
    )
    fit.add_argument("--quiet", action="store_true", help="no progress on stderr")
    fit.add_argument("--json", metavar="PATH", help="write the training report as JSON")
    fit.set_defaults(handler=run_fit)

    rollout = subparsers.add_parser("rollout", help="integrate a model from a start (RK4)")
    rollout.add_argument("model", help="model file (JSON)")
    rollout.add_argument("--start", type=vector, required=True, help="X1,...,Xd (-5,3 works)")
    rollout.add_argument("--dt", type=number(gt=0), required=True, help="time step, s")
    rollout.add_argument(
        "--steps", type=integer(ge=1, le=MAX_STEPS), required=True, help="RK4 steps"
    )
    rollout.add_argument("--out", required=True, help="trajectory CSV: t,x1..xd,v1..vd")
    rollout.add_argument("--json", metavar="PATH", help="write the summary as JSON")
    rollout.add_argument("--quiet", action="store_true", help="no progress on stderr")
    rollout.set_defaults(handler=run_rollout)

    plot = subparsers.add_parser("plot", help="streamlines, GMM, region C, confidence map")
    plot.add_argument("model", help="model file (JSON)")
    plot.add_argument("--out", required=True, help="figure to write (PNG; .svg, .pdf also)")
    plot.add_argument("--demos", help="demonstrations CSV to overlay (with reproductions)")
    plot.add_argument("--json", metavar="PATH", help="write a summary as JSON")
    plot.set_defaults(handler=run_plot)

    # `attractor demo` is the whole stack's demo (cli/launch.py); this was `demo` before.
    demo = subparsers.add_parser("examples", help="fit, verify and plot the bundled examples")
    demo.add_argument("--out-dir", default="out/demo", help="where models and plots go")
    demo.add_argument("--json", metavar="PATH", help="write the summary as JSON")
    demo.add_argument("--quiet", action="store_true", help="no per-attempt lines")
    demo.set_defaults(handler=run_demo)


def run_fit(args: argparse.Namespace) -> int:
    import numpy as np

    from shared.ds import FitOptions, load_demos

    check_files({"DEMOS": args.demos}, {"--out": args.out, "--json": args.json})
    options = FitOptions.from_dict(
        {
            **given(
                k_min=args.k_min,
                k_max=args.k_max,
                restarts=args.restarts,
                random_state=args.seed,
            ),
            "multi_attractor": args.multi_attractor,
            "check_region": not args.no_region,
            "region": {**given(mesh_per_dim=args.mesh), "interior": args.region_interior},
        }
    )
    demos = load_demos(args.demos)
    target = None if args.target is None else np.array(args.target)
    if target is not None and len(target) != demos[0].dim:
        raise UsageError(
            f"--target has {len(target)} values; the demonstrations have dimension {demos[0].dim}"
        )
    progress = None if args.quiet else _progress
    model = _fit(demos, options, target, progress)
    report = model.report
    # The attempt lines were the progress on stderr: stdout gets the verdict only.
    print(report.summary(attempts=args.quiet))
    if report.passed or args.keep_failed:
        model.save(args.out)  # atomically
        print(f"wrote {args.out}")
    else:
        print(f"not written: {args.out} (no K passed every check; --keep-failed writes it)")
    if args.json:
        written = report.passed or args.keep_failed
        write_json(args.json, {"model": args.out if written else None, **report.to_dict()})
    return 0 if report.passed else 1


def run_rollout(args: argparse.Namespace) -> int:
    import numpy as np

    from shared.ds import load_model

    check_files({"MODEL": args.model}, {"--out": args.out, "--json": args.json})
    model = load_model(args.model)
    start = np.array(args.start)
    if len(start) != model.dim:
        raise UsageError(f"--start has {len(start)} values; the model has dimension {model.dim}")
    if not np.isfinite(args.dt * args.steps):
        raise UsageError(f"--dt {args.dt:g} times --steps {args.steps} overflows the time axis")
    end = _stream_rollout(model, start, args.dt, args.steps, args.out, quiet=args.quiet)
    gap = np.linalg.norm(model.attractors - end, axis=1)
    summary = {
        "out": args.out,
        "steps": args.steps,
        "dt": args.dt,
        "end": end.tolist(),
        "nearest_attractor": int(gap.argmin()),
        "distance_to_attractor": float(gap.min()),
        "confident_start": bool(model.confident(start)),
    }
    print(f"end {np.round(end, 6).tolist()}, {gap.min():.3g} from attractor {gap.argmin()}")
    if not summary["confident_start"]:
        print("warning: the start lies where the model is not confident (confidence map)")
    print(f"wrote {args.out}")
    if args.json:
        write_json(args.json, summary)
    return 0


def _stream_rollout(model, start, dt: float, steps: int, out: str, quiet: bool):
    """Integrate and write `out` chunk by chunk (memory stays small however many steps),
    with progress on stderr for a long run; UsageError as soon as the state is not finite."""
    import numpy as np

    d = model.dim
    header = ",".join(["t", *[f"x{i + 1}" for i in range(d)], *[f"v{i + 1}" for i in range(d)]])
    end = start

    def write(path: Path) -> None:
        nonlocal end
        began = last_report = time.monotonic()
        with path.open("w") as handle:
            handle.write(header + "\n")
            done, x = 0, start
            while True:
                count = min(ROLLOUT_CHUNK, steps - done)
                first = 0 if done == 0 else done + 1  # the step of the chunk's first row
                with np.errstate(all="ignore"):  # overflow is reported below, as one line
                    chunk = model.rollout(x, dt=dt, steps=count)[0 if done == 0 else 1 :]
                    velocity = model.velocity(chunk)
                bad = ~(np.isfinite(chunk).all(axis=1) & np.isfinite(velocity).all(axis=1))
                if bad.any():
                    step = first + int(np.argmax(bad))
                    raise UsageError(
                        f"the trajectory is not finite from step {step} (t = {step * dt:.6g});"
                        " a smaller --dt?"
                    )
                t = (first + np.arange(len(chunk))) * dt
                np.savetxt(handle, np.column_stack([t, chunk, velocity]), delimiter=",")
                done += count
                x = chunk[-1]
                if done >= steps:
                    break
                if not quiet and time.monotonic() - last_report >= PROGRESS_EVERY_S:
                    last_report = time.monotonic()
                    rate = done / (last_report - began)
                    print(
                        f"step {done}/{steps} ({done / steps:.1%}),"
                        f" about {(steps - done) / rate:.0f} s left",
                        file=sys.stderr,
                        flush=True,
                    )
        end = x

    write_atomically(out, write)
    return end


def run_plot(args: argparse.Namespace) -> int:
    from shared.ds import DemoError, load_demos, load_model
    from shared.ds.plot import plot_model

    check_files(
        {"MODEL": args.model, "--demos": args.demos}, {"--out": args.out, "--json": args.json}
    )
    image_format = _image_format(args.out)
    model = load_model(args.model)
    demos = load_demos(args.demos) if args.demos else None
    if demos and demos[0].dim != model.dim:
        raise DemoError(f"the demonstrations have dimension {demos[0].dim}, the model {model.dim}")
    write_atomically(args.out, lambda path: plot_model(model, path, demos, format=image_format))
    print(f"wrote {args.out}")
    if args.json:
        write_json(args.json, {"out": args.out, "dim": model.dim, "k": model.n_components})
    return 0


def _image_format(out: str) -> str:
    """The figure's format from --out's suffix; no suffix is PNG (written to that name)."""
    from matplotlib.figure import Figure

    suffix = Path(out).suffix.lower().lstrip(".")
    if not suffix:
        return "png"
    known = Figure().canvas.get_supported_filetypes()
    if suffix not in known:
        raise UsageError(f"--out {out}: unknown image type .{suffix} (use .png, .svg or .pdf)")
    return suffix


def run_demo(args: argparse.Namespace) -> int:
    """Fit, verify, plot and report on each bundled example."""
    import numpy as np

    from shared.ds import FitOptions, load_demos
    from shared.ds.plot import plot_model

    out = Path(args.out_dir)
    examples = sorted(EXAMPLES.glob("*.csv"))
    summary_path = Path(args.json) if args.json else out / "summary.json"
    outputs = {
        f"--out-dir {out / (csv.stem + ext)}": out / (csv.stem + ext)
        for csv in examples
        for ext in (".json", ".png")
    }
    check_files(
        {f"example {csv.name}": csv for csv in examples},
        {**outputs, "--json" if args.json else "--out-dir summary": summary_path},
    )
    progress = None if args.quiet else (lambda line: print("  " + line, flush=True))
    summary = {}
    for csv in examples:
        name = csv.stem
        print(f"== {name} ({csv})", flush=True)
        demos = load_demos(csv)
        model = _fit(demos, FitOptions(), None, progress)
        report = model.report
        for line in report.summary(attempts=args.quiet).splitlines():
            print("  " + line)
        model.save(out / f"{name}.json")
        title = f"{name}: K={model.n_components}"
        write_atomically(
            out / f"{name}.png",
            lambda path, m=model, d=demos, t=title: plot_model(m, path, d, t, format="png"),
        )
        ends = model.rollout(np.array([d.x[0] for d in demos]), dt=_dt(demos), steps=900)[-1]
        summary[name] = {
            "dim": model.dim,
            "n_demos": len(demos),
            "k": model.n_components,
            "passed": report.passed,
            "locally_stable": report.locally_stable,
            "converged_fraction": report.converged_fraction,
            "region_volume_ratio": report.volume_ratio,
            "fit_seconds": report.seconds,
            "max_end_error": float(np.linalg.norm(ends - model.attractors[0], axis=1).max()),
            "model": str(out / f"{name}.json"),
            "plot": str(out / f"{name}.png"),
        }
        print(f"  wrote {out / name}.json and {out / name}.png\n", flush=True)
    write_json(summary_path, summary)
    print(f"summary: {summary_path}")
    return 0 if all(s["passed"] for s in summary.values()) else 1


def _progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _fit(demos, options, targets, progress):
    """The fitted model; UsageError when the data's scales defeat the arithmetic (a singular
    covariance, NaN parameters): never a traceback, never a NaN model."""
    import numpy as np

    from shared.ds import fit
    from shared.ds.demos import stack

    try:
        model = fit(demos, options=options, targets=targets, progress=progress)
    except (np.linalg.LinAlgError, FloatingPointError, ZeroDivisionError) as error:
        X, V = stack(demos)
        raise UsageError(
            f"the fit failed numerically ({error}): the positions span"
            f" {np.ptp(X, axis=0).max():.3g} and the speeds reach"
            f" {np.linalg.norm(V, axis=1).max():.3g}; rescale the data to ordinary units"
        ) from None
    _check_finite_model(model)
    return model


def _check_finite_model(model) -> None:
    """A fit of degenerate data can end with NaN parameters: never call that a model."""
    import numpy as np

    for name in ("weights_", "means_", "covariances_", "attractors_"):
        if not np.all(np.isfinite(getattr(model, name))):
            raise UsageError(
                f"the fit gave non-finite {name.rstrip('_')}: the data are degenerate"
                " (check their scale and motion)"
            )


def _dt(demos) -> float:
    import numpy as np

    return float(np.median([d.t[-1] - d.t[0] for d in demos])) / 300
