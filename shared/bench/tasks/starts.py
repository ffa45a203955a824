"""From home, and from random joint configurations: where a user meets the arm.

From home: the arm at its catalogue home posture (where the simulator starts it and
teaching leaves it). Random: RANDOM_STARTS seeded joint configurations within the joint
limits whose hand lies inside the model's region C (`shared.bench.arms.random_postures`:
above the floor, no joint below it). Each reached when the hand came within REACH_M of
the goal; the controller brings a stalled arm home first (its `reposture` state).
"""

from __future__ import annotations

import numpy as np

from shared.bench.arms import random_postures
from shared.bench.provenance import log
from shared.bench.tasks.context import TaskContext
from shared.launch.robot_stack import StackError

RANDOM_STARTS = 20
QUICK_STARTS = 3
TIMEOUT_S = 40.0  # of simulation time per start: a re-posture and the motion after it


def _summary(reps) -> dict:
    errors = np.array([r.final_error_m for r in reps]) * 1e3
    times = [r.time_to_target_s for r in reps if r.reached]
    return {
        "starts": len(reps),
        "reached_fraction": float(np.mean([r.reached for r in reps])) if reps else None,
        "final_error_mm_median": round(float(np.median(errors)), 2) if reps else None,
        "final_error_mm_max": round(float(errors.max()), 2) if reps else None,
        "median_time_s": float(np.median(times)) if times else None,
        "max_time_s": float(max(times)) if times else None,
    }


def run(ctx: TaskContext, quick: bool) -> dict:
    stack = ctx.stack
    home = stack.reproduce(np.array(stack.spec.home, dtype=float), timeout_s=TIMEOUT_S)
    log(f"  {ctx.task}: from home {'reached' if home.reached else 'NOT reached'}")
    out = {
        "from_home": {
            "reached": home.reached,
            "final_error_mm": round(home.final_error_m * 1e3, 2),
            "time_to_target_s": home.time_to_target_s,
        }
    }
    region = ctx.model.region
    if region is None:
        out["random_starts"] = {"starts": 0, "why": "the model has no region C"}
        return out
    n = QUICK_STARTS if quick else RANDOM_STARTS
    postures = random_postures(stack.kinematics, stack.frame, region, n, seed=ctx.seed)
    runs, not_run = [], []
    for i, q in enumerate(postures):
        try:
            rep = stack.reproduce(q, timeout_s=TIMEOUT_S)
        except StackError as error:  # a start the bench could not set up: say so, go on
            not_run.append({"posture": np.round(q, 4).tolist(), "why": str(error)})
            log(f"  {ctx.task}: random start {i} not run: {error}")
            continue
        runs.append((q, rep))
        if not rep.reached:
            log(f"  {ctx.task}: random start {i} ended {rep.final_error_m * 1e3:.1f} mm away")
    out["random_starts"] = {
        **_summary([r for _, r in runs]),
        "seed": ctx.seed,
        "not_reached": [
            {"posture": np.round(q, 4).tolist(), "final_error_mm": round(r.final_error_m * 1e3, 1)}
            for q, r in runs
            if not r.reached
        ],
        "not_run": not_run,
    }
    return out
