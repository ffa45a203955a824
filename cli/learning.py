"""`attractor fit | rollout | plot | examples`: the learning core from the command line."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def register(subparsers: argparse._SubParsersAction) -> None:
    fit = subparsers.add_parser("fit", help="learn a stable DS from demonstrations (CSV)")
    fit.add_argument("demos", help="CSV with header demo,t,x1,...,xd[,v1,...,vd]")
    fit.add_argument("--out", required=True, help="model file to write (JSON)")
    # Option flags default to None: the options model fills in its own defaults.
    fit.add_argument(
        "--k-max", type=int, help="largest K the loop tries (default: FitOptions.k_max)"
    )
    fit.add_argument("--k-min", type=int, help="K the loop starts from (default: FitOptions.k_min)")
    fit.add_argument(
        "--restarts", type=int, help="fits per K before K + 1 (default: FitOptions.restarts)"
    )
    fit.add_argument("--seed", type=int, help="random_state (default: FitOptions.random_state)")
    fit.add_argument("--target", help="X1,...,Xd: the attractor (default: mean end point)")
    fit.add_argument(
        "--multi-attractor", action="store_true", help="one attractor per group of end points"
    )
    fit.add_argument("--no-region", action="store_true", help="skip the region-of-C check")
    fit.add_argument(
        "--mesh",
        type=int,
        help="region mesh nodes per dimension (default: RegionOptions.mesh_per_dim)",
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
    rollout.add_argument("--start", required=True, help="X1,...,Xd")
    rollout.add_argument("--dt", type=float, required=True)
    rollout.add_argument("--steps", type=int, required=True)
    rollout.add_argument("--out", required=True, help="trajectory CSV: t,x1..xd,v1..vd")
    rollout.add_argument("--json", metavar="PATH", help="write the summary as JSON")
    rollout.set_defaults(handler=run_rollout)

    plot = subparsers.add_parser("plot", help="streamlines, GMM, region C, confidence map")
    plot.add_argument("model", help="model file (JSON)")
    plot.add_argument("--out", required=True, help="figure to write (PNG)")
    plot.add_argument("--demos", help="demonstrations CSV to overlay (with reproductions)")
    plot.add_argument("--json", metavar="PATH", help="write a summary as JSON")
    plot.set_defaults(handler=run_plot)

    # `attractor demo` is the whole stack's demo (cli/launch.py); this was `demo` before.
    demo = subparsers.add_parser("examples", help="fit, verify and plot the bundled examples")
    demo.add_argument("--out-dir", default="out/demo", help="where models and plots go")
    demo.add_argument("--json", metavar="PATH", help="write the summary as JSON")
    demo.set_defaults(handler=run_demo)


def run_fit(args: argparse.Namespace) -> int:
    from shared.ds import FitOptions, fit, load_demos

    try:
        options = FitOptions.from_dict(
            {
                **_given(
                    k_min=args.k_min,
                    k_max=args.k_max,
                    restarts=args.restarts,
                    random_state=args.seed,
                ),
                "multi_attractor": args.multi_attractor,
                "check_region": not args.no_region,
                "region": {**_given(mesh_per_dim=args.mesh), "interior": args.region_interior},
            }
        )
        demos = load_demos(args.demos)
        target = _vector(args.target, "--target") if args.target else None
        progress = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
        model = fit(demos, options=options, targets=target, progress=progress)
    except ValueError as error:  # DemoError, OptionsError and malformed flags
        return _fail(str(error))
    report = model.report
    print(report.summary())
    if report.passed or args.keep_failed:
        _write_atomically(Path(args.out), lambda path: model.save(path))
        print(f"wrote {args.out}")
    else:
        print(f"not written: {args.out} (no K passed every check; --keep-failed writes it)")
    if args.json:
        _write_json(args.json, {"model": args.out, **report.to_dict()})
    return 0 if report.passed else 1


def run_rollout(args: argparse.Namespace) -> int:
    import numpy as np

    from shared.ds import ModelFileError, load_model

    try:
        model = load_model(args.model)
        start = _vector(args.start, "--start")
        if len(start) != model.dim:
            raise ValueError(
                f"--start has {len(start)} values; the model has dimension {model.dim}"
            )
        if args.dt <= 0 or args.steps < 1:
            raise ValueError(f"need --dt > 0 and --steps >= 1 (got {args.dt}, {args.steps})")
    except (ModelFileError, ValueError) as error:
        return _fail(str(error))
    path = model.rollout(start, dt=args.dt, steps=args.steps)
    velocity = model.velocity(path)
    t = np.arange(len(path)) * args.dt
    header = ",".join(["t", *[f"x{i + 1}" for i in range(model.dim)]])
    header += "," + ",".join(f"v{i + 1}" for i in range(model.dim))
    np.savetxt(
        args.out, np.column_stack([t, path, velocity]), delimiter=",", header=header, comments=""
    )
    gap = np.linalg.norm(model.attractors - path[-1], axis=1)
    summary = {
        "out": args.out,
        "steps": args.steps,
        "dt": args.dt,
        "end": path[-1].tolist(),
        "nearest_attractor": int(gap.argmin()),
        "distance_to_attractor": float(gap.min()),
        "confident_start": bool(model.confident(start)),
    }
    print(f"end {np.round(path[-1], 6).tolist()}, {gap.min():.3g} from attractor {gap.argmin()}")
    if not summary["confident_start"]:
        print("warning: the start lies where the model is not confident (confidence map)")
    print(f"wrote {args.out}")
    if args.json:
        _write_json(args.json, summary)
    return 0


def run_plot(args: argparse.Namespace) -> int:
    from shared.ds import DemoError, ModelFileError, load_demos, load_model
    from shared.ds.plot import plot_model

    try:
        model = load_model(args.model)
        demos = load_demos(args.demos) if args.demos else None
        if demos and demos[0].dim != model.dim:
            raise DemoError(
                f"the demonstrations have dimension {demos[0].dim}, the model {model.dim}"
            )
    except (ModelFileError, DemoError) as error:
        return _fail(str(error))
    plot_model(model, args.out, demos)
    print(f"wrote {args.out}")
    if args.json:
        _write_json(args.json, {"out": args.out, "dim": model.dim, "k": model.n_components})
    return 0


def run_demo(args: argparse.Namespace) -> int:
    """Fit, verify, plot and report on each bundled example."""
    import numpy as np

    from shared.ds import FitOptions, fit, load_demos
    from shared.ds.plot import plot_model

    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = {}
    for csv in sorted(EXAMPLES.glob("*.csv")):
        name = csv.stem
        print(f"== {name} ({csv})", flush=True)
        demos = load_demos(csv)
        model = fit(demos, FitOptions(), progress=lambda line: print("  " + line, flush=True))
        model.save(out / f"{name}.json")
        plot_model(model, out / f"{name}.png", demos, title=f"{name}: K={model.n_components}")
        ends = model.rollout(np.array([d.x[0] for d in demos]), dt=_dt(demos), steps=900)[-1]
        report = model.report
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
    path = args.json or out / "summary.json"
    _write_json(path, summary)
    print(f"summary: {path}")
    return 0 if all(s["passed"] for s in summary.values()) else 1


def _dt(demos) -> float:
    import numpy as np

    return float(np.median([d.t[-1] - d.t[0] for d in demos])) / 300


def _given(**flags) -> dict:
    """The option flags the user gave (the others are None)."""
    return {name: value for name, value in flags.items() if value is not None}


def _vector(text: str, flag: str):
    import numpy as np

    try:
        values = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise ValueError(f"{flag} must be comma-separated numbers, got {text!r}") from None
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{flag} has a NaN or infinite value: {text!r}")
    return values


def _fail(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return 2


def _write_json(path: str | Path, data: dict) -> None:
    Path(path).write_text(json.dumps(data, indent=1, default=float))


def _write_atomically(path: Path, write) -> None:
    """Write via a temporary file in the same folder, so a crash never leaves half a model."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    os.close(handle)
    try:
        write(temporary)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
