"""Item 3, Fig. 21-I: the target jumps through four positions during the motion.

From the first demonstration's start the arm reaches for the target at position 1; half
way through the unperturbed reach the target jumps to position 2, then, a hold later each
(the unperturbed reach's time, at least MIN_HOLD_S: time to get there), to 3 and 4. The
tracker plays the jumps (`--scenario shifts`) on the simulation clock: the simulator is
held (`pause()`) while the tracker starts, so that the jump times count from the arm's
start. Positions 2-4 move the target by up to SHIFT_M (see `shift_offsets`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shared.bench.tasks.context import TaskContext
from shared.bench.tasks.figures import shifts_figure
from shared.bench.tasks.stack import REACH_M, Reproduction
from shared.eval.robot_runs import box_distance, object_boxes
from shared.robots.ik import IKOptions, solve_position

SHIFT_M = 0.04
OBJECT_CLEARANCE_M = 0.03
MIN_HOLD_S = 2.0
TAIL_S = 6.0  # after the last jump, at most, to reach position 4


def shift_offsets(
    ctx: TaskContext,
    starts: np.ndarray | None = None,
    goal_of: Callable[[np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """(4, 3): the target's offsets for positions 1-4 (world frame), for a model whose
    goal for a target position is `goal_of` (default the trained model's) and whose
    demonstrations start at `starts` (default the taught ones').

    Directions tried in turn: away from the side the demonstrations come from, away and
    sideways either way, sideways, then back towards it; the first three whose goal is
    within reach and no nearer a scene object than min(the taught goal, 3 cm), at the
    largest size that gives three (the objects do not move with the target: the
    simulated ball stays where it is while the tracked target jumps).
    """
    stack = ctx.stack
    if starts is None:
        starts = np.array([ctx.demo_world(k)[0] for k in range(len(ctx.demos))])
    goal_of = goal_of or stack.goal
    approach = np.mean(starts, axis=0) - goal_of(stack.target)
    away = -np.array([approach[0], approach[1], 0.0])
    away /= max(np.linalg.norm(away), 1e-9)
    side = np.cross([0.0, 0.0, 1.0], away)
    directions = [away, away + side, away - side, side, -side, side - away, -side - away, -away]
    directions = [d / np.linalg.norm(d) for d in directions]
    boxes = object_boxes(stack.task.objects)
    clearance = min(float(box_distance(goal_of(stack.target), boxes)[0]), OBJECT_CLEARANCE_M)
    seed = stack.latest_posture()  # at rest at the goal
    for size in SHIFT_M * 0.75 ** np.arange(6):
        chosen = []
        for d in directions:
            goal = goal_of(stack.target + size * d)
            if box_distance(goal, boxes)[0] >= clearance and _reachable(stack, goal, seed):
                chosen.append(size * d)
            if len(chosen) == 3:
                return np.array([np.zeros(3), *chosen])
    raise ValueError(f"{stack.task.name}: no three target shifts keep the goal reachable")


def _reachable(stack, point: np.ndarray, seed: np.ndarray) -> bool:
    solution = solve_position(
        stack.kinematics, point, seed, tolerance=1e-4, max_iterations=300,
        options=IKOptions(null_gain=0.0, limit_margin=0.06),
    )  # fmt: skip
    return solution.error <= 1e-3


@dataclass
class ShiftRun:
    """One run through the positions: the path, when each jump came, and the time from
    each jump (positions 2, 3, ...) to within REACH_M of that position's goal (None: not
    before the next jump)."""

    rep: Reproduction
    goals: np.ndarray  # (n, 3), world
    onsets: np.ndarray  # (n,) s from the arm's start
    times: list[float | None]


def play_shifts(
    ctx: TaskContext,
    q0: np.ndarray,
    targets: np.ndarray,
    goals: np.ndarray,
    reach_s: float,
    start_controller: Callable[[], None] | None = None,
    first_at: float = 0.5,
) -> ShiftRun:
    """From q0, the target through `targets` (n, 3): the first jump `first_at` of the way
    through a reach of `reach_s`, the next ones max(MIN_HOLD_S, reach_s) apart;
    `start_controller` (default the stack's) starts the loop again once the tracker runs.
    The tracker is left at the last position (`ctx.ensure_loop()` puts the loop back)."""
    stack = ctx.stack
    hold = max(MIN_HOLD_S, reach_s)
    onsets = np.array([0.0, *(first_at * reach_s + hold * np.arange(len(targets) - 1))])
    stack.settle()
    held_ns = stack.pause()
    # The arm starts about one tick after the held one (exactly: see `late` below).
    t0 = held_ns / 1e9 + stack.period_s
    stack.start_tracker(
        "--scenario",
        "shifts",
        "--positions",
        ";".join(",".join(f"{c:.6f}" for c in p) for p in targets),
        "--times",
        ",".join(f"{t:.6f}" for t in [0.0, *(t0 + onsets[1:])]),
    )
    rep = stack.reproduce(
        q0,
        settled=False,
        resumed_by=start_controller or stack.start_controller,
        timeout_s=onsets[-1] + TAIL_S,
        min_duration_s=onsets[-1],
        goal_at=lambda t: goals[np.searchsorted(onsets, t, side="right") - 1],
    )
    late = t0 - rep.stamp0_ns / 1e9  # the jumps' times from the arm's actual start
    onsets[1:] += late
    times = []
    last = len(targets) - 1
    for i in range(1, last + 1):
        end = onsets[i + 1] if i < last else np.inf
        t = rep.time_to(goals[i], REACH_M, after_s=onsets[i])
        times.append(round(t - onsets[i], 3) if t is not None and t < end else None)
    return ShiftRun(rep, goals, onsets, times)


def run(ctx: TaskContext, quick: bool) -> dict:
    stack = ctx.stack
    unperturbed = ctx.shared["learning"][0] if "learning" in ctx.shared else None
    reach_s = (unperturbed.time_to_target_s if unperturbed else None) or 3.0
    targets = stack.target + shift_offsets(ctx)
    goals = np.array([stack.goal(p) for p in targets])
    played = play_shifts(ctx, ctx.demo_start_posture(0), targets, goals, reach_s)
    rep, times = played.rep, played.times
    shifts_figure(ctx.figure_path("shifts"), ctx.task, rep, goals, list(played.onsets))
    return {
        "shifts": {
            "reached_all": all(t is not None for t in times) and rep.reached,
            "times_s": times,
            "onsets_s": [round(float(t), 3) for t in played.onsets],
            "targets": targets.round(4).tolist(),
            "final_error_mm": round(rep.final_error_m * 1e3, 2),
        }
    }
