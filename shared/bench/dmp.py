"""`attractor bench dmp`: the paper's comparison with DMP (Sec. V-G, Figs. 24-28), in numbers.

Two data sets (shared.eval.pingpong, both synthesised; no recording ships with the paper):
(a) a noise-free 2-D curved motion, (b) 3-D ping-pong forehand demonstrations.
Ours: `shared.ds.fit` on the training demonstrations, run in the target's frame
(x_dot = f(x - g(t) + x*)), RK4. DMP: `shared.ds.dmp.DMP` fitted on ONE demonstration
(as in the paper), goal moved online, phase never re-indexed; "dmp pooled" is one DMP from
all training demonstrations (Sec. V-G4). Where `movement_primitives`
is installed, its DMP (smooth_scaling=True, the same Hoffmann/Pastor equations, with
alpha_y = D, beta_y = K / D) runs the same scenarios as a cross-check of ours.

Scenarios and metrics:
0. reproduction from the demonstration's own start: DTW and Hausdorff to it (Fig. 28a);
1. generalisation: unseen starts (2-D: true trajectories of the field; 3-D: held-out
   demonstrations) and a start in the middle of a demonstration, against the rest of the
   path: DTW distance (no window) and Hausdorff distance;
2. spatial perturbation: the target moves sideways early in the motion (a short smooth move,
   as a tracked ball moves), not delaying the arrival: overshoot past the new target along the
   demonstrated arrival direction, maximum curvature, final error;
3. temporal perturbation: the target moves farther or closer along the motion, so the duration
   changes: time to target, RMS jerk, deviation from the demonstrated arrival direction.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shared.bench.provenance import code_version, log, run_on, save_png
from shared.cli.paths import check_files, check_folder
from shared.cli.values import integer
from shared.files import write_json

DT = 0.01
MOVE = 0.25  # the target moves (min-jerk) over this share of the demonstration's duration
SHIFT = 0.3  # temporal perturbation: the target moves this share of the extent


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("dmp", help="the paper's comparison with DMP (Sec. V-G), in numbers")
    p.add_argument("--quick", action="store_true", help="fewer unseen starts (same output shape)")
    p.add_argument("--json", metavar="PATH", help="write the result as JSON")
    p.add_argument("--out-dir", default="out/dmp", help="JSON and overlay figures")
    p.add_argument(
        "--seed", type=integer(ge=0), default=0, help="seed of the fit and the ping-pong data"
    )
    p.set_defaults(handler=run)


# ---------------------------------------------------------------------------- methods
class Ours:
    """The learned DS run in the frame of a (moving) target."""

    name = "ours"

    def __init__(self, demos, seed: int) -> None:
        from shared.ds import FitOptions, fit

        t0 = time.perf_counter()
        self.model = fit(demos, FitOptions(random_state=seed))
        self.seconds = time.perf_counter() - t0
        self.k = int(self.model.n_components)
        self.passed = bool(getattr(self.model.report_, "passed", True))
        self.failure = getattr(self.model.report_, "failure", None)

    def rollout(self, x0: np.ndarray, goal, duration: float) -> np.ndarray:
        from shared.ds.moving_target import rollout_towards

        return rollout_towards(self.model, x0, goal, DT, int(round(duration / DT)))


class OurDMP:
    name = "dmp"

    def __init__(self, demo) -> None:
        from shared.ds.dmp import DMP

        t0 = time.perf_counter()
        self.dmp = DMP().fit(demo.x, demo.t)
        self.seconds = time.perf_counter() - t0

    def rollout(self, x0: np.ndarray, goal, duration: float) -> np.ndarray:
        return self.dmp.rollout(x0, goal, dt=DT, duration=duration)[1]


class PooledDMP(OurDMP):
    """Sec. V-G4: one DMP from several demonstrations (forcing terms pooled in phase)."""

    name = "dmp pooled"

    def __init__(self, demos) -> None:
        from shared.ds.dmp import DMP

        t0 = time.perf_counter()
        self.dmp = DMP().fit([d.x for d in demos], [d.t for d in demos])
        self.seconds = time.perf_counter() - t0


class ReferenceDMP:
    """movement_primitives' DMP with the same constants, stepped with the goal moved online."""

    name = "dmp (movement_primitives)"

    def __init__(self, demo, ours) -> None:
        from movement_primitives.dmp import DMP

        K, D = ours.dmp.stiffness, ours.dmp.damping_
        t0 = time.perf_counter()
        self.dmp = DMP(
            demo.x.shape[1],
            execution_time=float(demo.t[-1] - demo.t[0]),
            dt=DT,
            n_weights_per_dim=ours.dmp.n_basis,
            smooth_scaling=True,
            alpha_y=D,
            beta_y=K / D,
        )
        self.dmp.imitate(demo.t - demo.t[0], demo.x)
        self.seconds = time.perf_counter() - t0

    def rollout(self, x0: np.ndarray, goal, duration: float) -> np.ndarray:
        n = int(round(duration / DT))
        y = np.array(x0, dtype=float)
        yd = np.zeros_like(y)
        self.dmp.configure(t=0.0, start_y=y.copy(), start_yd=yd.copy(), goal_y=goal(0.0))
        self.dmp.reset()
        out = [y.copy()]
        for k in range(n):
            self.dmp.goal_y = np.asarray(goal(k * DT), dtype=float).copy()
            y, yd = self.dmp.step(y, yd)
            out.append(y.copy())
        return np.array(out)


# ---------------------------------------------------------------------------- scenarios
@dataclass
class Overlay:
    """What the overlay figure draws of one data set."""

    data: object  # pingpong.ComparisonData
    paths: dict[str, dict[str, np.ndarray]]  # scenario -> method -> trajectory
    goal0: np.ndarray  # the demonstrated target
    sides: dict[str, np.ndarray]  # spatial scenario -> its moved target
    along: np.ndarray  # the temporal scenarios' target shift


def run_dataset(ds, seed: int) -> tuple[dict, Overlay]:
    """Every method on every scenario of one data set (a pingpong.ComparisonData)."""
    from shared.eval import trajectory_metrics as tm
    from shared.motion.profiles import min_jerk_move

    demo = ds.dmp_demo
    goal0 = demo.x[-1]
    tau = float(demo.t[-1] - demo.t[0])
    extent = ds.extent
    tol = 0.01 * extent  # "at the target": within 1% of the motion's extent
    radius = 0.15 * extent  # arrival direction measured where the path enters this ball
    duration = 3.0 * tau
    arrival_dir = tm.approach_direction(demo.x, goal0, radius)

    methods = [Ours(ds.train, seed), OurDMP(demo), PooledDMP(ds.train)]
    try:
        methods.append(ReferenceDMP(demo, methods[1]))
    except ImportError:
        log("  movement_primitives not installed: no cross-check")
    fixed = min_jerk_move(goal0, goal0, 0.0, 1.0)
    scen: dict[str, dict] = {}
    paths: dict[str, dict] = {}

    def record(key: str, method, X: np.ndarray, metrics: dict) -> None:
        scen.setdefault(key, {})[method.name] = metrics
        paths.setdefault(key, {})[method.name] = X

    # 0. reproduction from the demonstration's start
    for m in methods:
        X = tm.cut_at_arrival(m.rollout(demo.x[0], fixed, duration), goal0, tol)
        record("reproduce", m, X, {
            "dtw": tm.dtw_distance(X, demo.x, window=None),
            "hausdorff": tm.hausdorff_distance(X, demo.x),
            "rms_jerk": tm.rms_jerk(X, DT),
        })  # fmt: skip

    # 1. generalisation: unseen starts and a start in the middle of the demonstration
    mid = int(0.4 * len(demo.x))
    cases = list(ds.unseen) + [("middle of the demonstration", demo.x[mid:])]
    for i, (label, ref) in enumerate(cases):
        key = f"generalise_{i}" if i < len(cases) - 1 else "generalise_middle"
        for m in methods:
            X = tm.cut_at_arrival(m.rollout(ref[0], fixed, duration), goal0, tol)
            record(key, m, X, {
                "case": label,
                "dtw": tm.dtw_distance(X, ref, window=None),
                "hausdorff": tm.hausdorff_distance(X, ref),
            })  # fmt: skip

    # 2. spatial perturbation: the target moves sideways (both ways) at 0.2 tau
    side = np.cross(arrival_dir, np.eye(len(goal0))[-1]) if len(goal0) == 3 else None
    if side is None:
        side = np.array([-arrival_dir[1], arrival_dir[0]])
    side = side / np.linalg.norm(side)
    sides = {}
    for key, sign in (("spatial_left", 1.0), ("spatial_right", -1.0)):
        g_side = goal0 + sign * 0.25 * extent * side
        sides[key] = g_side
        moving = min_jerk_move(goal0, g_side, 0.2 * tau, MOVE * tau)
        for m in methods:
            X = m.rollout(demo.x[0], moving, duration)
            Xc = tm.cut_at_arrival(X, g_side, tol)
            record(key, m, Xc, {
                "overshoot": tm.overshoot(X, g_side, direction=arrival_dir, radius=radius),
                "max_curvature": tm.max_curvature(X[: len(Xc)], DT),
                "final_error": tm.final_error(X[: int(round(1.5 * tau / DT)) + 1], g_side),
                "final_error_3tau": tm.final_error(X, g_side),
                "goal": g_side.tolist(),
            })  # fmt: skip

    # 3. temporal perturbation: the target moves along the arrival direction, away from the
    # hand (farther) or towards it (closer), by 30% of the extent
    along = SHIFT * extent * arrival_dir
    for key, factor in (("temporal_farther", 1.0), ("temporal_closer", -1.0)):
        g_new = goal0 + factor * along
        moving = min_jerk_move(goal0, g_new, 0.2 * tau, MOVE * tau)
        for m in methods:
            X = m.rollout(demo.x[0], moving, duration)
            Xc = tm.cut_at_arrival(X, g_new, tol)
            record(key, m, Xc, {
                "time_to_target": tm.time_to_target(X, g_new, DT, tol),
                "rms_jerk": tm.rms_jerk(Xc, DT),
                "approach_deviation_deg": tm.approach_deviation_deg(
                    X, demo.x, g_new, radius, goal_ref=goal0
                ),
                "goal": g_new.tolist(),
            })  # fmt: skip

    cross = {}
    if len(methods) == 4:  # compared over the demonstrated duration (docs/learning.md)
        for key, per in paths.items():
            a, b = per["dmp"], per["dmp (movement_primitives)"]
            n = min(len(a), len(b), int(round(tau / DT)) + 1)
            cross[key] = float(np.max(np.linalg.norm(a[:n] - b[:n], axis=1)) / extent)
    result = {
        "dataset": ds.name,
        "title": ds.title,
        "n_train": len(ds.train),
        "dmp_demonstration": int(demo.label),
        "extent": extent,
        "tolerance": tol,
        "arrival_radius": radius,
        "fit": {
            m.name: {
                "seconds": m.seconds,
                **(
                    {"k": m.k, "passed": m.passed, "failure": m.failure} if m.name == "ours" else {}
                ),
            }
            for m in methods
        },
        "scenarios": scen,
        "dmp_vs_movement_primitives_max_gap_over_extent": cross,
    }
    return result, Overlay(ds, paths, goal0, sides, along)


# ---------------------------------------------------------------------------- output
ROWS = (
    ("reproduce", ("dtw", "hausdorff", "rms_jerk")),
    ("generalise_", ("dtw", "hausdorff")),
    ("generalise_middle", ("dtw", "hausdorff")),
    ("spatial", ("overshoot", "max_curvature", "final_error", "final_error_3tau")),
    ("temporal_farther", ("time_to_target", "rms_jerk", "approach_deviation_deg")),
    ("temporal_closer", ("time_to_target", "rms_jerk", "approach_deviation_deg")),
)


def print_table(results: list[dict]) -> None:
    for r in results:
        names = list(next(iter(r["scenarios"].values())).keys())
        ours = r["fit"]["ours"]
        checks = "passed its checks" if ours["passed"] else f"FAILED its checks: {ours['failure']}"
        print(
            f"\n{r['title']}: ours K={ours['k']} on {r['n_train']} demos ({ours['seconds']:.2f} s,"
            f" {checks}); DMP on demonstration {r['dmp_demonstration']}"
        )
        short = {"dmp (movement_primitives)": "dmp (m_p)"}
        head = f"{'scenario':34s} {'metric':24s}" + "".join(
            f"{short.get(n, n):>12s}" for n in names
        )
        print(head)
        print("-" * len(head))
        for key, per in r["scenarios"].items():
            metrics = next(m for k, m in ROWS if key.startswith(k))
            label = per[names[0]].get("case", key) if key.startswith("generalise") else key
            for metric in metrics:
                vals = "".join(f"{per[n][metric]:12.4g}" for n in names)
                print(f"{label[:34]:34s} {metric:24s}{vals}")
        if r["dmp_vs_movement_primitives_max_gap_over_extent"]:
            gaps = r["dmp_vs_movement_primitives_max_gap_over_extent"]
            print(
                "cross-check: our DMP vs movement_primitives over the demonstrated duration,"
                f" largest gap / extent: {max(gaps.values()):.2%} (per scenario in the JSON)"
            )


def overlay_figure(draws: list[Overlay], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = (
        ("generalise", "generalisation (unseen starts, middle start)"),
        ("spatial_left", "spatial perturbation (left)"),
        ("spatial_right", "spatial perturbation (right)"),
        ("temporal_farther", "temporal: target farther"),
        ("temporal_closer", "temporal: target closer"),
    )
    colors = {
        "ours": "tab:red",
        "dmp": "tab:blue",
        "dmp pooled": "tab:green",
        "dmp (movement_primitives)": "tab:cyan",
    }
    styles = {"ours": "-", "dmp": "-", "dmp pooled": "--", "dmp (movement_primitives)": ":"}
    fig, axes = plt.subplots(len(draws), 5, figsize=(17, 3.4 * len(draws)), squeeze=False)
    for row, dr in zip(axes, draws, strict=True):
        ds = dr.data
        for ax, (key, title) in zip(row, panels, strict=True):
            for d in ds.train:
                ax.plot(d.x[:, 0], d.x[:, 1], color="0.7", lw=1)
            keys = [k for k in dr.paths if k.startswith(key)]
            seen = set()
            for k in keys:
                for name, X in dr.paths[k].items():
                    ax.plot(X[:, 0], X[:, 1], styles[name], color=colors[name], lw=1.3,
                            label=None if name in seen else name)  # fmt: skip
                    ax.plot(X[0, 0], X[0, 1], "ko", ms=3)
                    seen.add(name)
            g0 = dr.goal0
            ax.plot(g0[0], g0[1], "k*", ms=9)
            if key.startswith("spatial"):
                g = dr.sides[key]
            elif key.startswith("temporal"):
                g = g0 + (1.0 if key.endswith("farther") else -1.0) * dr.along
            else:
                g = None
            if g is not None:
                ax.annotate("", xy=g[:2], xytext=g0[:2], arrowprops={"arrowstyle": "->"})
                ax.plot(g[0], g[1], "g*", ms=9)
            ax.set_title(f"{ds.title.split(' ')[0]} {title}", fontsize=9)
            ax.set_aspect("equal", adjustable="datalim")
            ax.tick_params(labelsize=7)
        row[0].legend(fontsize=7, loc="best")
        if len(dr.goal0) == 3:
            row[0].set_ylabel("x-y projection", fontsize=8)
    fig.suptitle("Ours (red) vs DMP on one demonstration (blue; movement_primitives dotted) and"
                 " pooled (green dashed); demonstrations grey; targets (1) black, (2) green",
                 fontsize=10)  # fmt: skip
    fig.tight_layout()
    save_png(fig, path, dpi=65)


def run(args: argparse.Namespace) -> int:
    check_files(outputs={"--json": args.json})
    check_folder("--out-dir", args.out_dir)
    from shared.eval import pingpong

    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # At the start: the modules are imported from this state.
    version, ran_on = code_version(), run_on()
    t0 = time.perf_counter()
    results, draws = [], []
    for name in pingpong.DATASETS:
        log(f"{name}: fitting and running the scenarios")
        result, draw = run_dataset(pingpong.comparison_data(name, args.seed, args.quick), args.seed)
        results.append(result)
        draws.append(draw)
    wall = time.perf_counter() - t0
    print_table(results)
    print(f"\nbench dmp ran in {wall:.1f} s")
    payload = {
        "benchmark": "dmp",
        "wall_seconds": wall,
        "code_version": version,
        **ran_on,
        "datasets": results,
    }
    write_json(out_dir / "dmp.json", payload, newline=False)
    if args.json:
        write_json(args.json, payload, newline=False)
    overlay_figure(draws, out_dir / "dmp_overlays.png")
    log(f"figure: {out_dir / 'dmp_overlays.png'}")
    return 0
