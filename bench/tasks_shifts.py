"""Item 3, Fig. 21-I: the target jumps through four positions during the motion.

From the first demonstration's start the arm reaches for the target at position 1; half
way through the unperturbed reach the target jumps to position 2, then, HOLD_S later each
(time to get there), to 3 and 4. The tracker plays the jumps (`--scenario shifts`) on the
simulation clock: the simulator is held (`pause()`) while the tracker starts, so that the
jump times count from the arm's start. Positions 2-4 move the target by SHIFT_M: away
from the side the demonstrations come from, then sideways either way, shrunk until the
goal there is within the arm's reach.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bench.tasks_context import TaskContext
from bench.tasks_figures import shifts_figure
from bench.tasks_stack import REACH_M, Reproduction
from shared.robots.ik import IKOptions, solve_position

SHIFT_M = 0.04
MIN_HOLD_S = 2.0
TAIL_S = 6.0  # after the last jump, at most, to reach position 4


def shift_offsets(
    ctx: TaskContext,
    starts: np.ndarray | None = None,
    goal_of: Callable[[np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """(4, 3): the target's offsets for positions 1-4 (world frame). Default: from the
    taught demonstrations' starts and the trained model's goal for a target position."""
    stack = ctx.stack
    if starts is None:
        starts = np.array([ctx.demo_world(k)[0] for k in range(len(ctx.demos))])
    goal_of = goal_of or stack.goal
    approach = np.mean(starts, axis=0) - goal_of(stack.target)
    away = -np.array([approach[0], approach[1], 0.0])
    away /= max(np.linalg.norm(away), 1e-9)
    side = np.cross([0.0, 0.0, 1.0], away)
    seed = stack.latest_posture()  # at rest at the goal
    for size in SHIFT_M * 0.75 ** np.arange(6):
        offsets = np.array([np.zeros(3), size * away, size * (away + side), size * (away - side)])
        goals = [goal_of(stack.target + o) for o in offsets]
        if all(_reachable(stack, g, seed) for g in goals):
            return offsets
    return offsets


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
    `start_controller` (default the stack's) starts the loop again once the tracker runs."""
    stack = ctx.stack
    hold = max(MIN_HOLD_S, reach_s)
    onsets = np.array([0.0, *(first_at * reach_s + hold * np.arange(len(targets) - 1))])
    stack.wait_rest()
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
    try:
        rep = stack.reproduce(
            q0,
            settled=False,
            resumed_by=start_controller or stack.start_controller,
            timeout_s=onsets[-1] + TAIL_S,
            min_duration_s=onsets[-1],
            goal_at=lambda t: goals[np.searchsorted(onsets, t, side="right") - 1],
        )
    finally:
        ctx.restore()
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
