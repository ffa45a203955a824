"""The 50 Hz loop with one robot, through the real services: hub, real-time PyBullet
simulator and controller processes over Zenoh (a `shared.launch.robot_stack.RobotStack`).

The arm does reach after reach: every few seconds this process displaces it to one of
the task's start postures (a `Perturbation`), so the controller drives it most of the
time rather than holding it converged. Three runs, one after the other on the same
simulator:
- `deadline`: the controller's timer on absolute deadlines (ours);
- `sleep`: the same controller with `--timer sleep`, a `time.sleep(period)` after each
  tick (the loop a user writes first: the baseline);
- `event`: `--lockstep` on the real-time simulator, each state answered on arrival: the
  state-to-command latency of the loop itself, without the wait for the next tick.
Lateness, compute and missed ticks come from the controller's own statistics (`--json`
at exit, the `ControllerStatus.ticks` fields); the state-to-command latency is measured
here, the command's arrival minus the stamp of the state it answers (one clock: one
machine), per run and per 10 s window for the spread, after each run's first second.
"""

from __future__ import annotations

import collections
import contextlib
import json
import threading
import time
from pathlib import Path

import numpy as np

from shared.bench.spread import Spread, percentiles
from shared.launch.robot_stack import StackError

WINDOW_S = 10.0  # state-to-command p99 per window of this length: the spread
# The states that queued while the controller was starting are answered in a burst at
# its first ticks: the latency figures leave out each run's first second.
WARM_UP_S = 1.0
RESET_EVERY_S = 2.5  # a new reach this often


def run_loop(stack, task, model_path: Path, seconds: float, event_seconds: float) -> dict:
    """The three runs on a started `RobotStack` (hub and real-time simulator up)."""
    # (arrival ns, answered state's stamp, its receipt by the controller, command's stamp)
    arrivals: list[tuple[int, int, int | None, int]] = []
    subscriber = stack.bus.subscribe(
        stack.bus.keys.command(stack.robot),
        lambda m: arrivals.append(
            (time.time_ns(), m.state_stamp_ns, m.state_received_ns, m.header.stamp_ns)
        ),
    )
    stack.displace_to(task.q_goal)  # on the demonstrations' branch, as after teaching
    stack.set_target(task.target)
    stop = threading.Event()
    reaches = threading.Thread(target=_reach_again, args=(stack, task, stop), daemon=True)
    reaches.start()
    runs = {}
    try:
        for name, flags, duration in (
            ("deadline", ["--timer", "deadline"], seconds),
            ("sleep", ["--timer", "sleep"], seconds),
            ("event", ["--lockstep"], event_seconds),
        ):
            runs[name] = _one_run(stack, model_path, name, flags, duration, arrivals)
    finally:
        stop.set()
        reaches.join(5.0)
        subscriber.undeclare()
        stack.stop_controller()
    return runs


def _reach_again(stack, task, stop: threading.Event) -> None:
    starts = task.starts(64, seed=1)
    k = 0
    while not stop.wait(RESET_EVERY_S):
        # No state for a moment (the machine is busy): the next reach, next time.
        with contextlib.suppress(StackError):
            stack.displace_to(starts[k % len(starts)])
        k += 1


def _one_run(
    stack, model_path: Path, name: str, flags: list[str], seconds: float, arrivals
) -> dict:
    out = stack.work_dir / f"controller-{name}.json"
    first_status = len(stack.trace.statuses)
    stack.start_controller(
        "--model-file", str(model_path), *flags, "--duration", str(seconds), "--json", str(out)
    )
    begin = time.time_ns()
    stack.controller.wait(seconds + 60)
    end = time.time_ns()
    status = json.loads(out.read_text())[stack.robot]
    modes = collections.Counter(s.state for s in stack.trace.statuses[first_status:])
    first = begin + int(WARM_UP_S * 1e9)
    kept = [r for r in list(arrivals) if first <= r[0] <= end and r[1] > 0]
    return {
        "seconds": seconds,
        "ticks": status["ticks"],
        "state_to_command_ms": _latency([(a, a - s) for a, s, _, _ in kept]),
        "hops_ms": _hops(kept),
        "modes": dict(modes),
    }


def _hops(kept: list[tuple[int, int, int | None, int]]) -> dict:
    """The latency split where the command says when its state arrived: the state's
    trip (simulator stamp to the controller's receipt, the bus and the decoding), the
    controller (receipt to the command's stamp: the hand-off to the loop and the tick),
    and the command's trip (its stamp to its arrival here)."""
    rows = [(a, s, r, c) for a, s, r, c in kept if r]
    if not rows:
        return {"count": 0}
    ms = np.array([(r - s, c - r, a - c) for a, s, r, c in rows], dtype=float) / 1e6
    return {
        "state_to_controller": percentiles(ms[:, 0]),
        "controller": percentiles(ms[:, 1]),
        "command_to_arrival": percentiles(ms[:, 2]),
    }


def _latency(samples: list[tuple[int, int]]) -> dict:
    """Percentiles of (arrival ns, latency ns) pairs, and the p99 per window (spread)."""
    if not samples:
        return {"count": 0}
    arrival = np.array([a for a, _ in samples], dtype=float)
    latency = np.array([d for _, d in samples], dtype=float) / 1e6
    result = percentiles(latency)
    window = ((arrival - arrival[0]) // (WINDOW_S * 1e9)).astype(int)
    p99s = [float(np.percentile(latency[window == w], 99)) for w in np.unique(window)]
    result["p99_per_window"] = Spread.of(p99s).as_dict()
    return result
