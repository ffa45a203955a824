"""Item 6, Sec. V-G: the DMP baseline in the same closed loop, beside ours, on the iCub's
ping-pong task.

DMP: `shared.ds.dmp` fitted to ONE taught demonstration (the first, in the target's frame;
the paper's comparison), written as a DMP file and driven by the same controller process
(`attractor controller --policy dmp --model-file`, shared.control.dmp_policy: phase one
period per tick, state from the measured hand, goal in the target's frame). Ours: the
trained model (`TASK@production`). Each runs, on the same stack:
- from the first demonstration's start (the DMP's own demonstration);
- generalisation: the starts of a GRID x GRID grid over the generalisation section's plane
  (tasks_generalisation), reached fraction and time;
- target shifts: the shift section's four positions (tasks_shifts.play_shifts), the time
  to each new goal and the side the hand arrives from: the direction from where the path
  last enters a ball of ARRIVAL_RADIUS_M around the goal, against the demonstrations'
  (in the target's frame); the right side is within RIGHT_SIDE_DEG of it. Only the first
  jump comes mid-motion; the arm has come to rest before the later ones (a DMP then
  begins a new motion);
- side shifts (the paper's spatial perturbation, Figs. 25-26): one jump across the
  demonstrations' arrival direction, SIDE_FRACTION of their extent, SIDE_AT of the way
  through the reach, to either side; reached, time, arrival side;
- a push half way and the slowed robot (velocity limits halved), as the perturbations
  section does.
"How far from the demonstrated path": the largest distance from a point of the run's path
to the nearest point of any demonstration (directed Hausdorff, world, the target where it
was taught), after a shift to the path's own target (the demonstrations moved with it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.bench.arms import grid_points, grid_postures
from shared.bench.provenance import log
from shared.bench.tasks.context import TaskContext
from shared.bench.tasks.perturbations import PUSH_S, UP, VELOCITY_SCALES, push_force
from shared.bench.tasks.shifts import ShiftRun, _reachable, play_shifts, shift_offsets
from shared.bench.tasks.stack import Reproduction
from shared.control import TargetFrame
from shared.eval.robot_runs import deviation
from shared.eval.trajectory_metrics import approach_direction

GRID = 4
QUICK_GRID = 3
TIMEOUT_S = 20.0  # of simulation time per run
ARRIVAL_RADIUS_M = 0.03
RIGHT_SIDE_DEG = 45.0
SIDE_FRACTION = 0.25  # of the demonstrations' extent (as `bench dmp`'s spatial perturbation)
SIDE_AT = 0.2  # the sideways jump comes this far through the unperturbed reach


@dataclass(frozen=True)
class Method:
    name: str
    model: tuple[str, ...] | None  # the controller's model flags (None: TASK@production)
    attractor: np.ndarray  # in the target's frame

    def start(self, ctx: TaskContext, *extra: str) -> None:
        ctx.stack.start_controller(*extra, model=self.model)

    def goal(self, ctx: TaskContext, target: np.ndarray | None = None) -> np.ndarray:
        stack = ctx.stack
        if target is None:
            frame = stack.frame
        else:
            frame = TargetFrame(np.asarray(target, dtype=float), stack.frame.rotation)
        return frame.to_world(self.attractor[None])[0]


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(u @ v, -1.0, 1.0))))


def _demo_points(ctx: TaskContext, target: np.ndarray | None = None) -> np.ndarray:
    shift = 0.0 if target is None else np.asarray(target) - ctx.stack.target
    return np.concatenate([ctx.demo_world(k) for k in range(len(ctx.demos))]) + shift


def demo_arrival(ctx: TaskContext, attractor: np.ndarray) -> np.ndarray:
    """The demonstrations' mean direction of arrival at the goal, target's frame."""
    u = np.mean([approach_direction(d.x, attractor, ARRIVAL_RADIUS_M) for d in ctx.demos], axis=0)
    return u / np.linalg.norm(u)


def _run(
    ctx: TaskContext, method: Method, q0: np.ndarray, timeout_s: float = TIMEOUT_S, **options
) -> Reproduction:
    """One run from q0, from rest (an arm left stuck goes back to the goal first:
    TaskStack.settle)."""
    goal = method.goal(ctx)
    return ctx.stack.reproduce(q0, timeout_s=timeout_s, goal_at=lambda t: goal, **options)


def generalisation(ctx: TaskContext, methods: list[Method], quick: bool) -> tuple[dict, dict]:
    stack = ctx.stack
    n_demos = len(ctx.demos)
    demo_starts = np.array([ctx.demo_world(k)[0] for k in range(n_demos)])
    seeds = [ctx.demo_start_posture(k) for k in range(n_demos)]
    n = QUICK_GRID if quick else GRID
    points = grid_points(demo_starts, stack.task.objects, n)
    starts, postures = grid_postures(stack.kinematics, points, demo_starts, seeds)
    log(f"  dmp: {len(starts)} reachable starts of a {n} x {n} grid")
    demos = _demo_points(ctx)
    out: dict = {"starts": len(starts), "grid": f"{n} x {n}"}
    paths: dict = {}
    for method in methods:
        method.start(ctx)
        runs = [_run(ctx, method, q) for q in postures]
        paths[method.name] = runs
        reached = np.array([r.reached for r in runs])
        times = [r.time_to_target_s for r in runs if r.reached]
        devs = [deviation(r.x, demos) for r in runs]
        out[method.name] = {
            "reached_fraction": float(reached.mean()) if len(runs) else None,
            "median_time_s": float(np.median(times)) if times else None,
            "median_deviation_m": round(float(np.median(devs)), 4) if devs else None,
            "max_deviation_m": round(float(np.max(devs)), 4) if devs else None,
        }
    return out, paths


def arrivals(ctx: TaskContext, played: ShiftRun, targets: np.ndarray, method: Method) -> list:
    """Per new position (2, 3, ...): the arrival direction's angle to the demonstrations'."""
    reference = demo_arrival(ctx, method.attractor)
    demos = np.concatenate([d.x for d in ctx.demos])  # target's frame
    rep, rotation = played.rep, ctx.stack.frame.rotation
    out = []
    last = len(targets) - 1
    for i in range(1, last + 1):
        end = played.onsets[i + 1] if i < last else np.inf
        keep = (rep.t >= played.onsets[i]) & (rep.t < end)
        local = (rep.x[keep] - targets[i]) @ rotation
        u = approach_direction(local, method.attractor, ARRIVAL_RADIUS_M)
        angle = _angle(u, reference) if np.any(u) else None
        out.append(
            {
                "position": i + 1,
                "mid_motion": i == 1,
                "arrival_deg": None if angle is None else round(angle, 1),
                "right_side": angle is not None and angle <= RIGHT_SIDE_DEG,
                "deviation_from_demos_m": round(deviation(local, demos), 4) if keep.any() else None,
            }
        )
    return out


def shifts(ctx: TaskContext, methods: list[Method], unperturbed: dict) -> tuple[dict, dict]:
    stack = ctx.stack
    ours = methods[0]
    targets = stack.target + shift_offsets(ctx, goal_of=lambda p: ours.goal(ctx, p))
    out: dict = {"targets": targets.round(4).tolist()}
    played_runs = {}
    for method in methods:
        reach_s = unperturbed[method.name].time_to_target_s or 3.0
        goals = np.array([method.goal(ctx, p) for p in targets])
        played = play_shifts(
            ctx,
            ctx.demo_start_posture(0),
            targets,
            goals,
            reach_s,
            start_controller=lambda m=method: m.start(ctx),
        )
        ctx.ensure_loop()  # the target still again, the trained model's controller
        played_runs[method.name] = played
        side = arrivals(ctx, played, targets, method)
        out[method.name] = {
            "reached_all": all(t is not None for t in played.times) and played.rep.reached,
            "times_s": played.times,
            "onsets_s": [round(float(t), 3) for t in played.onsets],
            "arrivals": side,
            "right_side_after_mid_motion_shift": side[0]["right_side"],
            "final_error_mm": round(played.rep.final_error_m * 1e3, 2),
        }
    return out, played_runs


def side_offsets(ctx: TaskContext, ours: Method) -> dict[str, np.ndarray]:
    """The target's jumps across the demonstrations' arrival direction (horizontal), both
    ways, SIDE_FRACTION of the demonstrations' extent, shrunk until both goals are reachable."""
    stack = ctx.stack
    approach = stack.frame.rotation @ demo_arrival(ctx, ours.attractor)
    side = np.cross(approach, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    X = np.concatenate([d.x for d in ctx.demos])
    size = SIDE_FRACTION * float((X.max(axis=0) - X.min(axis=0)).max())
    seed = stack.latest_posture()
    for scale in 0.75 ** np.arange(6):
        offsets = {"left": scale * size * side, "right": -scale * size * side}
        goals = [ours.goal(ctx, stack.target + o) for o in offsets.values()]
        if all(_reachable(stack, g, seed) for g in goals):
            break
    return offsets


def side_shifts(ctx: TaskContext, methods: list[Method], unperturbed: dict) -> tuple[dict, dict]:
    """The paper's spatial perturbation: one sideways jump early in the motion."""
    stack = ctx.stack
    out: dict = {"at_fraction_of_reach": SIDE_AT}
    runs: dict = {}
    for key, offset in side_offsets(ctx, methods[0]).items():
        targets = np.array([stack.target, stack.target + offset])
        out[key] = {"offset_m": offset.round(4).tolist()}
        runs[key] = {}
        for method in methods:
            reach_s = unperturbed[method.name].time_to_target_s or 3.0
            played = play_shifts(
                ctx,
                ctx.demo_start_posture(0),
                targets,
                np.array([method.goal(ctx, p) for p in targets]),
                reach_s,
                start_controller=lambda m=method: m.start(ctx),
                first_at=SIDE_AT,
            )
            ctx.ensure_loop()
            runs[key][method.name] = played
            arrival = arrivals(ctx, played, targets, method)[0]
            out[key][method.name] = {
                "reached": played.times[0] is not None,
                "time_s": played.times[0],
                "arrival_deg": arrival["arrival_deg"],
                "right_side": arrival["right_side"],
                "deviation_from_demos_m": arrival["deviation_from_demos_m"],
            }
    return out, runs


def perturbations(ctx: TaskContext, methods: list[Method], unperturbed: dict) -> dict:
    demos = _demo_points(ctx)
    out: dict = {"push": {}, "slowed": {}}
    q0 = ctx.demo_start_posture(0)
    for method in methods:
        base = unperturbed[method.name]
        start_distance = float(np.linalg.norm(base.x[0] - method.goal(ctx)))
        pushed_at: list[float] = []

        def push_half_way(s, stamp0, x, m=method, d=start_distance, at=pushed_at) -> None:
            if not at and np.linalg.norm(x - m.goal(ctx)) < 0.5 * d:
                s.push(tuple(push_force(s) * UP), PUSH_S)
                at.append((s.trace.poses[-1][0] - stamp0) / 1e9)

        method.start(ctx)
        pushed = _run(ctx, method, q0, during=push_half_way)
        method.start(ctx, "--velocity-scale", f"{VELOCITY_SCALES[0]:g}")
        slowed = _run(ctx, method, q0, timeout_s=2 * TIMEOUT_S)
        for key, rep in (("push", pushed), ("slowed", slowed)):
            out[key][method.name] = {
                "reached": rep.reached,
                "deviation_m": round(deviation(rep.x, base.x), 4),
                "deviation_from_demos_m": round(deviation(rep.x, demos), 4),
                "time_to_target_s": rep.time_to_target_s,
                "unperturbed_time_s": base.time_to_target_s,
            }
    return out


def run(ctx: TaskContext, quick: bool) -> dict:
    from shared.ds.dmp import fit_dmp

    dmp = fit_dmp(ctx.demos, demo=0)
    dmp_file = ctx.out_dir / f"{ctx.task}_dmp.json"
    dmp.save(dmp_file)
    methods = [
        Method("ours", None, np.asarray(ctx.model.attractor, dtype=float)),
        Method("dmp", ("--policy", "dmp", "--model-file", str(dmp_file)), dmp.goal_),
    ]
    demos = _demo_points(ctx)
    ctx.stack.settle()
    if ctx.stack.rest_posture is None:  # where a stuck arm is put back (no learning run)
        ctx.stack.rest_posture = ctx.stack.latest_posture()
    try:
        unperturbed = {}
        for method in methods:
            method.start(ctx)
            unperturbed[method.name] = _run(ctx, method, ctx.demo_start_posture(0))
        general, general_paths = generalisation(ctx, methods, quick)
        shifted, shift_runs = shifts(ctx, methods, unperturbed)
        sideways, side_runs = side_shifts(ctx, methods, unperturbed)
        perturbed = perturbations(ctx, methods, unperturbed)
    finally:
        ctx.ensure_loop()
    from shared.bench.tasks.dmp_figures import generalisation_figure, shifts_figure

    shifts_figure(
        ctx.figure_path("dmp_shifts"),
        ctx,
        shift_runs,
        f"{ctx.task}: ours (red) and DMP (blue) while the target jumps through 1-4",
    )
    shifts_figure(
        ctx.figure_path("dmp_side_shifts"),
        ctx,
        {f"{m} {side}": runs[m] for side, runs in side_runs.items() for m in runs},
        f"{ctx.task}: the target jumps sideways (1 -> 2) early in the motion, both ways",
    )
    generalisation_figure(ctx.figure_path("dmp_generalisation"), ctx, general_paths)
    return {
        "task": ctx.task,
        "dmp_file": str(dmp_file),
        "dmp_demonstration": 0,
        "dmp_tau_s": round(dmp.tau_, 3),
        "reproduction": {
            m.name: {
                "reached": unperturbed[m.name].reached,
                "final_error_mm": round(unperturbed[m.name].final_error_m * 1e3, 2),
                "time_to_target_s": unperturbed[m.name].time_to_target_s,
                "deviation_from_demos_m": round(deviation(unperturbed[m.name].x, demos), 4),
            }
            for m in methods
        },
        "generalisation": general,
        "shifts": shifted,
        "side_shifts": sideways,
        **perturbed,
        "arrival_radius_m": ARRIVAL_RADIUS_M,
        "right_side_deg": RIGHT_SIDE_DEG,
    }
