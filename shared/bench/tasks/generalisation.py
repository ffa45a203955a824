"""Item 2, Fig. 21-II: starts on a grid over a plane of the arm's workspace.

The plane and the starts on it are `shared.bench.arms.grid_plane` and `grid_postures`
(what the controller tests draw from too): horizontal, at the mean height of the
demonstrations' starts; a grid point is a start when position IK from the nearest
demonstration's start posture reaches it, away from the scene objects (the arm would
start inside the container's wall). The grid is refined until at least MIN_STARTS points
are starts (fewer with --quick).
"""

from __future__ import annotations

import numpy as np

from shared.bench.arms import grid_plane, grid_points, grid_postures
from shared.bench.provenance import log
from shared.bench.tasks.context import TaskContext
from shared.bench.tasks.figures import grid_figure
from shared.bench.tasks.stack import REACH_M

MIN_STARTS = 50
GRID_SIZES = (8, 9, 10, 12)
QUICK_GRID = 3
TIMEOUT_S = 20.0  # of simulation time per start


def run(ctx: TaskContext, quick: bool) -> dict:
    stack = ctx.stack
    n_demos = len(ctx.demos)
    demo_starts = np.array([ctx.demo_world(k)[0] for k in range(n_demos)])
    seeds = [ctx.demo_start_posture(k) for k in range(n_demos)]
    lower, upper, height = grid_plane(demo_starts)
    for n in (QUICK_GRID,) if quick else GRID_SIZES:
        clear = grid_points(demo_starts, stack.task.objects, n)
        starts, postures = grid_postures(stack.kinematics, clear, demo_starts, seeds)
        if quick or len(starts) >= MIN_STARTS:
            break
    log(f"  {ctx.task}: {len(starts)} reachable starts of a {n} x {n} grid")
    reached, times, errors, ended = [], [], [], []
    ctx.shared["generalisation"] = runs = []  # (posture, run): the slowed robot's references
    for i, q in enumerate(postures):
        rep = stack.reproduce(q, timeout_s=TIMEOUT_S)
        runs.append((q, rep))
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
