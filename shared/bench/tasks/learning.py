"""Item 1, Table IV's robot rows: the closed loop from each demonstration's start, scored
against the demonstrations (MPP..CPV), beside the paper's KATANA and HOAP rows.

Units: the paper does not state them. MPP and MPV are ratios (a largest error over a mean
path length) and compare as they are. APP, CPP, APV and CPV carry a length (a squared
error over a length), so they scale with the unit: we report them in centimetres (and
cm/s), the unit under which the paper's rows are self-consistent for arms this size
(in metres, APP 0.21 with MPP 0.34 would need paths longer than 1.8 m: APP <= MPP^2 L),
and in metres in `metrics_m`.
"""

from __future__ import annotations

import numpy as np

from shared.bench.tasks.context import TaskContext
from shared.bench.tasks.figures import learning_figure
from shared.eval.robot_runs import metrics_against_demos
from shared.eval.table_iv import PAPER_TABLE_IV_ROBOTS

TIMEOUT_S = 20.0  # of simulation time per reproduction
UNIT_SCALE = 100.0  # metres -> centimetres


def run(ctx: TaskContext, quick: bool) -> dict:
    stack = ctx.stack
    reproductions = [ctx.reproduce_from_demo(k, timeout_s=TIMEOUT_S) for k in range(len(ctx.demos))]
    ctx.shared["learning"] = reproductions
    runs = [(r.t, stack.frame.to_local(r.x)) for r in reproductions]
    demos = [(d.t, d.x) for d in ctx.demos]
    paper = PAPER_TABLE_IV_ROBOTS.get(ctx.task)
    learning_figure(
        ctx.figure_path("learning"),
        ctx.task,
        [ctx.demo_world(k) for k in range(len(ctx.demos))],
        [d.t - d.t[0] for d in ctx.demos],
        reproductions,
        stack.goal(),
    )
    return {
        "n_demos": len(ctx.demos),
        "K": ctx.model.K,
        "model": f"{ctx.model.name}@{ctx.model.version}",
        "model_passed": ctx.model.passed,
        "metrics": metrics_against_demos(runs, demos, scale=UNIT_SCALE),
        "metrics_m": metrics_against_demos(runs, demos),
        "units": "APP, CPP in cm; APV, CPV in cm/s; MPP, MPV ratios",
        "paper": None
        if paper is None
        else {"n_demos": paper["n_demos"], "K": paper["K"], **paper["metrics"]},
        "reproductions": [
            {
                "reached": r.reached,
                "final_error_mm": round(r.final_error_m * 1e3, 2),
                "time_to_target_s": r.time_to_target_s,
                "demo_duration_s": round(float(d.t[-1] - d.t[0]), 3),
            }
            for r, d in zip(reproductions, ctx.demos, strict=True)
        ],
        "all_reached": all(r.reached for r in reproductions),
        "demo_path_length_m": float(
            np.mean([np.sum(np.linalg.norm(np.diff(d.x, axis=0), axis=1)) for d in ctx.demos])
        ),
    }
