"""Item 5, the paper's second KATANA experiment (Sec. V-C, Fig. 21): System 5 on the arm.

System 5 is learned from its own demonstrations (shared.eval.system5_katana, as `bench
systems` learns it) and mapped into the KATANA's workspace: its attractor 10 cm above the
brick of the katana_brick scene (the object), its demonstrations 0.3 m across. The model
file goes to the controller (`--model-file`), the tracker holds the target on the brick
(`--scenario static --position`), and the same lock-step loop runs:
- reproductions from the mapped demonstrations' starts (the true System 5 trajectories,
  carried over): reached, final error, time, and how far the arm's path strays from the
  true trajectory from that start;
- target shifts (Fig. 21-I): the brick jumps through four positions during the motion
  (tasks_shifts.play_shifts), times to each new goal.
"""

from __future__ import annotations

import numpy as np

from shared.bench.provenance import log
from shared.bench.tasks.context import TaskContext
from shared.bench.tasks.figures import shifts_figure
from shared.bench.tasks.shifts import play_shifts, shift_offsets
from shared.bench.tasks.stack import Reproduction
from shared.eval.robot_runs import deviation

TIMEOUT_S = 25.0  # of simulation time per reproduction
QUICK_STARTS = 3


def _figure(path, runs: list[Reproduction], demos: list[np.ndarray], goal: np.ndarray) -> None:
    from shared.bench.tasks.figures import _pyplot, _save, _speed

    plt = _pyplot()
    fig, (top, side, speed) = plt.subplots(1, 3, figsize=(13, 4))
    for k, demo in enumerate(demos):
        label = "System 5 (true, mapped)" if k == 0 else None
        top.plot(demo[:, 0], demo[:, 1], color="0.6", lw=2.5, alpha=0.6, label=label)
        side.plot(demo[:, 0], demo[:, 2], color="0.6", lw=2.5, alpha=0.6)
    for k, rep in enumerate(runs):
        label = "KATANA, closed loop" if k == 0 else None
        top.plot(rep.x[:, 0], rep.x[:, 1], color="tab:red", lw=1, label=label)
        side.plot(rep.x[:, 0], rep.x[:, 2], color="tab:red", lw=1)
        speed.plot(rep.t, _speed(rep.t, rep.x), color="tab:red", lw=1)
    for ax, (i, j, names) in ((top, (0, 1, "xy")), (side, (0, 2, "xz"))):
        ax.scatter(goal[i], goal[j], marker="*", color="k", s=100, zorder=5, label="attractor")
        ax.set_xlabel(f"{names[0]} (m)")
        ax.set_ylabel(f"{names[1]} (m)")
        ax.set_aspect("equal", adjustable="datalim")
    top.legend(fontsize=7)
    top.set_title("System 5 on the KATANA: top view", fontsize=9)
    side.set_title("side view", fontsize=9)
    speed.set_xlabel("time (s)")
    speed.set_ylabel("speed (m/s)")
    speed.set_title("speed profiles", fontsize=9)
    fig.tight_layout()
    _save(fig, path)


def run(ctx: TaskContext, quick: bool) -> dict:
    from shared.eval.system5_katana import system5_katana

    stack = ctx.stack
    learned = system5_katana(seed=ctx.seed)
    model_file = ctx.out_dir / "system5_katana.json"
    learned.model.save(model_file)
    report = learned.model.report
    log(
        f"  system 5: K={learned.model.n_components}, mapped x{learned.mapping.scale:.4f} m,"
        f" checks {'passed' if report.passed else 'FAILED'}"
    )
    obj = learned.object_position
    attractor = learned.model.attractors_[0]
    goal = obj + attractor
    demos = [d.x + obj for d in learned.demos]
    position = ",".join(f"{c:.6f}" for c in obj)
    stack.start_tracker("--scenario", "static", "--position", position)
    model = ("--model-file", str(model_file))
    stack.start_controller(model=model)
    stack.settle()  # at rest at System 5's goal: where an arm left stuck goes back to
    saved_rest, stack.rest_posture = stack.rest_posture, stack.latest_posture()
    try:
        runs = []
        for demo in demos[:QUICK_STARTS] if quick else demos:
            rep = stack.reproduce(
                stack.start_posture(demo), timeout_s=TIMEOUT_S, goal_at=lambda t: goal
            )
            runs.append(rep)
        reach_s = float(np.median([r.time_to_target_s or TIMEOUT_S for r in runs]))
        # The object jumps: positions 2-4 from the demonstrations' side, as for the tasks.
        starts = np.array([d[0] for d in demos])

        def goal_of(target):  # the offset from the task's target carried to the object
            return np.asarray(target) - stack.target + goal

        offsets = shift_offsets(ctx, starts, goal_of)
        goals = np.array([goal + o for o in offsets])
        played = play_shifts(
            ctx,
            stack.start_posture(demos[0]),
            obj + offsets,
            goals,
            reach_s,
            start_controller=lambda: stack.start_controller(model=model),
        )
    finally:
        stack.rest_posture = saved_rest
        ctx.ensure_loop()
    _figure(ctx.figure_path("system5"), runs, demos[: len(runs)], goal)
    shifts_figure(
        ctx.figure_path("system5_shifts"),
        "System 5 on the KATANA",
        played.rep,
        played.goals,
        list(played.onsets),
    )
    per_start = [
        {
            "reached": r.reached,
            "final_error_mm": round(r.final_error_m * 1e3, 2),
            "time_s": r.time_to_target_s,
            "deviation_from_system5_m": round(deviation(r.x, d), 4),
        }
        for r, d in zip(runs, demos, strict=False)
    ]
    reached = [r.reached for r in runs]
    return {
        "robot": "katana",
        "object": obj.round(4).tolist(),
        "goal": goal.round(4).tolist(),
        "model_file": str(model_file),
        "K": learned.model.n_components,
        "checks_passed": bool(report.passed),
        "region_converged_fraction": report.regions[0]["converged_fraction"],
        "scale_m_per_unit": learned.mapping.scale,
        "reached": all(reached),
        "reached_fraction": float(np.mean(reached)),
        "final_error_m": float(max(r.final_error_m for r in runs)),
        "time_s": float(np.median([r.time_to_target_s or np.nan for r in runs])),
        "deviation_from_system5_m": float(
            np.median([p["deviation_from_system5_m"] for p in per_start])
        ),
        "starts": per_start,
        "shifts": {
            "reached_all": all(t is not None for t in played.times) and played.rep.reached,
            "times_s": played.times,
            "onsets_s": [round(float(t), 3) for t in played.onsets],
            "targets": (obj + offsets).round(4).tolist(),
            "final_error_mm": round(played.rep.final_error_m * 1e3, 2),
        },
    }
