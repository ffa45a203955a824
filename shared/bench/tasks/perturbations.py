"""Item 4: a push mid-motion, and the slowed robot (velocity limits halved).

Both from the first demonstration's start, against the unperturbed run from there (the
learning section's). The push: upwards on the end-effector link for PUSH_S, sent when the
hand has covered half its distance to the goal (the simulator applies it at the tick it
arrives), PUSH_FACTOR times the force that the weakest joint's effort limit can just hold
there (|J^T F| against each joint's effort), at most MAX_PUSH_N. Velocity motors hold
against anything less (measured: 1.0x moved the HOAP-3's hand 0.6 mm, 1.5x 12 cm, 3x
23 cm); the iCub's catalogue efforts (5e4 N m) hold against MAX_PUSH_N.

The slowed robot: controllers with `--velocity-scale 0.5` and `0.25`, so the IK scales
every joint velocity to at most that share of its limit (direction kept), from the first
demonstration's start and from every SLOWED_GRID_EVERY-th start of the generalisation
grid, each against the unslowed run from there. Deviation: the largest distance from a
point of the perturbed path to the unperturbed path.
"""

from __future__ import annotations

import numpy as np

from shared.bench.tasks.context import TaskContext
from shared.bench.tasks.figures import perturbations_figure
from shared.eval.robot_runs import deviation

UP = np.array([0.0, 0.0, 1.0])
PUSH_FACTOR = 1.5
MAX_PUSH_N = 60.0
PUSH_S = 0.2
VELOCITY_SCALES = (0.5, 0.25)
SLOWED_GRID_EVERY = 5  # every 5th grid start (1 with --quick: the 3 x 3 grid's few)
TIMEOUT_S = 20.0


def push_force(stack) -> float:
    """N: PUSH_FACTOR times what the weakest joint can just hold at the present posture."""
    J = stack.kinematics.fk_jacobian(stack.latest_posture())[1]
    torque_per_newton = np.abs(J.T @ UP)
    efforts = np.array([j.effort for j in stack.spec.joints])
    holdable = np.min(efforts / np.maximum(torque_per_newton, 1e-9))
    return float(min(PUSH_FACTOR * holdable, MAX_PUSH_N))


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
    pushed: dict[str, float] = {}

    def push_half_way(s, stamp0: int, x: np.ndarray) -> None:
        if not pushed and np.linalg.norm(x - s.goal()) < 0.5 * start_distance:
            force = push_force(s)
            s.push(tuple(force * UP), PUSH_S)
            pushed.update(at_s=(s.trace.poses[-1][0] - stamp0) / 1e9, force_n=force)

    pushed_run = stack.reproduce(q0, timeout_s=TIMEOUT_S, during=push_half_way)
    references = [("first demonstration", q0, unperturbed)]
    grid = ctx.shared.get("generalisation", [])
    every = 1 if quick else SLOWED_GRID_EVERY
    references += [(f"grid {i}", q, rep) for i, (q, rep) in enumerate(grid) if i % every == 0]
    slowed_runs: dict[float, list] = {}
    for scale in VELOCITY_SCALES:
        stack.start_controller("--velocity-scale", f"{scale:g}")  # the last one stays
        slowed_runs[scale] = [
            stack.reproduce(q, timeout_s=TIMEOUT_S / scale) for _, q, _ in references
        ]
    perturbations_figure(
        ctx.figure_path("perturbations"),
        ctx.task,
        {
            "unperturbed": unperturbed,
            "push": pushed_run,
            **{f"slowed {s:g}x": runs[0] for s, runs in slowed_runs.items()},
        },
        stack.goal(),
    )
    return {
        "push": {
            **_summary(pushed_run, unperturbed),
            "force_n": [0.0, 0.0, round(pushed["force_n"], 2)] if pushed else None,
            "duration_s": PUSH_S,
            "pushed_at_s": pushed.get("at_s"),
        },
        "slowed": {f"{scale:g}": _slowed(references, runs) for scale, runs in slowed_runs.items()},
    }


def _slowed(references, runs) -> dict:
    """One velocity scale: each start's deviation from its unslowed run, and the worst."""
    each = [
        {"start": name, **_summary(rep, reference)}
        for (name, _, reference), rep in zip(references, runs, strict=True)
    ]
    return {
        "starts": len(each),
        "reached_fraction": float(np.mean([e["reached"] for e in each])),
        "max_deviation_m": max(e["deviation_m"] for e in each),
        "runs": each,
    }
