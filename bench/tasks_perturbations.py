"""Item 4: a push mid-motion, and the slowed robot (velocity limits halved).

Both from the first demonstration's start, against the unperturbed run from there (the
learning section's). The push: PUSH_N upwards on the end-effector link for PUSH_S, sent
when the hand has covered half its distance to the goal (the simulator applies it at the
tick it arrives). The slowed robot: a controller with `--velocity-scale 0.5`, so the IK
scales every joint velocity to at most half its limit (direction kept). Deviation: the
largest distance from a point of the perturbed path to the unperturbed path.
"""

from __future__ import annotations

import numpy as np

from bench.tasks_context import TaskContext
from bench.tasks_figures import perturbations_figure
from shared.eval.robot_runs import deviation

PUSH_N = (0.0, 0.0, 40.0)
PUSH_S = 0.3
VELOCITY_SCALE = 0.5
TIMEOUT_S = 20.0


def _summary(rep, unperturbed) -> dict:
    return {
        "reached": rep.reached,
        "deviation_m": round(deviation(rep.x, unperturbed.x), 5),
        "final_error_mm": round(rep.final_error_m * 1e3, 2),
        "time_to_target_s": rep.time_to_target_s,
        "unperturbed_time_s": unperturbed.time_to_target_s,
    }


def run(ctx: TaskContext, quick: bool) -> dict:
    stack = ctx.stack
    q0 = ctx.demo_start_posture(0)
    unperturbed = (
        ctx.shared["learning"][0]
        if "learning" in ctx.shared
        else stack.reproduce(q0, timeout_s=TIMEOUT_S)
    )
    start_distance = float(np.linalg.norm(unperturbed.x[0] - stack.goal()))
    pushed_at: list[float] = []

    def push_half_way(s, stamp0: int, x: np.ndarray) -> None:
        if not pushed_at and np.linalg.norm(x - s.goal()) < 0.5 * start_distance:
            s.push(PUSH_N, PUSH_S)
            pushed_at.append((s.trace.poses[-1][0] - stamp0) / 1e9)

    pushed = stack.reproduce(q0, timeout_s=TIMEOUT_S, during=push_half_way)
    stack.start_controller("--velocity-scale", f"{VELOCITY_SCALE:g}")
    try:
        slowed = stack.reproduce(q0, timeout_s=2 * TIMEOUT_S)
    finally:
        ctx.restore()
    perturbations_figure(
        ctx.figure_path("perturbations"),
        ctx.task,
        {"unperturbed": unperturbed, "push": pushed, "slowed": slowed},
        stack.goal(),
    )
    return {
        "push": {
            **_summary(pushed, unperturbed),
            "force_n": list(PUSH_N),
            "duration_s": PUSH_S,
            "pushed_at_s": pushed_at[0] if pushed_at else None,
        },
        "slowed": {**_summary(slowed, unperturbed), "velocity_scale": VELOCITY_SCALE},
    }
