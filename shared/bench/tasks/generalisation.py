"""Item 2, Fig. 21-II: starts on a grid over a plane of the arm's workspace.

The plane is horizontal, at the mean height of the demonstrations' starts, over their
(x, y) extent widened by half of it on each side (at least 5 cm). A grid point is a start
when the arm reaches it: position IK from the nearest demonstration's start posture (the
branch the task was shown on) comes within 1 mm, inside the joint limits; points within
3 cm of a scene object are left out (the arm would start inside the container's wall).
The grid is refined until at least MIN_STARTS points are starts (fewer with --quick).
"""

from __future__ import annotations

import numpy as np

from shared.bench.provenance import log
from shared.bench.tasks.context import TaskContext
from shared.bench.tasks.figures import grid_figure
from shared.bench.tasks.stack import REACH_M
from shared.eval.robot_runs import box_distance, object_boxes, plane_grid
from shared.robots.ik import IKOptions, solve_position

MIN_STARTS = 50
GRID_SIZES = (8, 9, 10, 12)
QUICK_GRID = 3
OBJECT_MARGIN_M = 0.03
IK_TOLERANCE_M = 1e-3
TIMEOUT_S = 20.0  # of simulation time per start
SOLVE = IKOptions(null_gain=0.0, limit_margin=0.06)


def plane_of(demo_starts: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    lo, hi = demo_starts[:, :2].min(axis=0), demo_starts[:, :2].max(axis=0)
    pad = np.maximum(0.5 * (hi - lo), 0.05)
    return lo - pad, hi + pad, float(demo_starts[:, 2].mean())


def reachable_starts(ctx: TaskContext, points: np.ndarray, seeds: list[np.ndarray], demo_starts):
    """(points kept, their postures): IK from the nearest demonstration's start posture."""
    kinematics = ctx.stack.kinematics
    keep, postures = [], []
    for p in points:
        nearest = int(np.argmin(np.linalg.norm(demo_starts - p, axis=1)))
        solution = solve_position(
            kinematics,
            p,
            seeds[nearest],
            tolerance=IK_TOLERANCE_M / 10,
            max_iterations=300,
            options=SOLVE,
        )
        if solution.error <= IK_TOLERANCE_M:
            keep.append(p)
            postures.append(solution.q)
    return np.array(keep).reshape(-1, 3), postures


def run(ctx: TaskContext, quick: bool) -> dict:
    stack = ctx.stack
    n_demos = len(ctx.demos)
    demo_starts = np.array([ctx.demo_world(k)[0] for k in range(n_demos)])
    seeds = [ctx.demo_start_posture(k) for k in range(n_demos)]
    lower, upper, height = plane_of(demo_starts)
    boxes = object_boxes(stack.task.objects)
    for n in (QUICK_GRID,) if quick else GRID_SIZES:
        grid = plane_grid(lower, upper, height, n)
        clear = grid[box_distance(grid, boxes) > OBJECT_MARGIN_M]
        starts, postures = reachable_starts(ctx, clear, seeds, demo_starts)
        if quick or len(starts) >= MIN_STARTS:
            break
    log(f"  {ctx.task}: {len(starts)} reachable starts of a {n} x {n} grid")
    reached, times, errors, ended = [], [], [], []
    for i, q in enumerate(postures):
        rep = stack.reproduce(q, timeout_s=TIMEOUT_S)
        reached.append(rep.reached)
        times.append(rep.time_to_target_s if rep.reached else np.nan)
        errors.append(rep.final_error_m)
        ended.append(rep.ended)
        if not rep.reached:
            where = np.round(starts[i], 3)
            log(f"  {ctx.task}: start {where} ended {rep.final_error_m * 1e3:.1f} mm away")
    reached_arr, times_arr = np.array(reached, dtype=bool), np.array(times, dtype=float)
    grid_figure(
        ctx.figure_path("generalisation"),
        ctx.task,
        starts,
        reached_arr,
        times_arr,
        demo_starts,
        [ctx.demo_world(k) for k in range(n_demos)],
        stack.goal(),
        REACH_M * 1e3,
    )
    return {
        "generalisation": {
            "starts": len(starts),
            "grid": f"{n} x {n}",
            "candidates": int(n * n),
            "near_objects": int(n * n - len(clear)),
            "unreachable": int(len(clear) - len(starts)),
            "reached_fraction": float(reached_arr.mean()) if len(starts) else None,
            "median_time_s": float(np.nanmedian(times_arr)) if reached_arr.any() else None,
            "max_time_s": float(np.nanmax(times_arr)) if reached_arr.any() else None,
            "plane": {"z": height, "x": [lower[0], upper[0]], "y": [lower[1], upper[1]]},
            "not_reached": [
                {"start": s.round(4).tolist(), "final_error_mm": round(e * 1e3, 1), "ended": how}
                for s, ok, e, how in zip(starts, reached, errors, ended, strict=True)
                if not ok
            ],
        }
    }
