"""The second part of `attractor bench runtime`: what runs at 50 Hz, the bus, the trainer.

One hub for the loop and scaling runs; the tick breakdown first (no simulator running),
then the one-robot loop on the real-time simulator (`shared.bench.runtime.loop`), then the
simulator stopped and the scaling runs (`shared.bench.runtime.scaling`), then `attractor
bench bus` and `attractor bench trainer` (each brings up its own processes). The
machine (cores, load average before and after, niceness) goes with the figures.
"""

from __future__ import annotations

import contextlib
import os
import platform
import signal
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from shared.bench.report import fmt

ARM = "icub"  # the paper's 7-DOF arm and its task (icub_pingpong)
FULL_ROBOTS = (1, 10, 50, 100, 200)
QUICK_ROBOTS = (50,)
# The loop's figures, each timer beside the other: (JSON key, label).
LOOP_FIGURES = (
    ("lateness_p50_ms", "lateness p50"),
    ("lateness_p99_ms", "lateness p99"),
    ("lateness_max_ms", "lateness max"),
    ("compute_p50_ms", "compute p50"),
    ("compute_p99_ms", "compute p99"),
    ("period_mean_ms", "mean period"),
)


@dataclass(frozen=True)
class Plan:
    quick: bool
    loop_s: float  # each of the deadline and the sleep runs
    event_s: float  # the event-driven (answer on arrival) run
    robots: tuple[int, ...]
    scaling_s: float  # per scaling point
    trainer_jobs: int
    trainer_healthz_s: float

    @classmethod
    def of(cls, quick: bool, robots: str | None = None) -> Plan:
        counts = QUICK_ROBOTS if quick else FULL_ROBOTS
        if robots:
            try:
                counts = tuple(int(n) for n in robots.split(","))
            except ValueError:
                raise ValueError(f"--robots {robots!r}: expected counts like 1,10,50") from None
            if not counts or min(counts) < 1:
                raise ValueError(f"--robots {robots!r}: counts must be at least 1")
        if quick:
            return cls(True, 4.0, 3.0, counts, 3.0, 2, 2.0)
        return cls(False, 60.0, 20.0, counts, 8.0, 12, 10.0)


def machine(load_before: tuple[float, float, float]) -> dict:
    from shared.bench.provenance import cpu_model

    model = cpu_model()
    load_after = os.getloadavg()
    cores = os.cpu_count()
    return {
        "cpu": model,
        "cores": cores,
        "python": platform.python_version(),
        "nice": os.nice(0),
        "load_average_before": [round(x, 2) for x in load_before],
        "load_average_after": [round(x, 2) for x in load_after],
        "description": f"{model or platform.machine()}, {cores} cores, load average "
        f"{load_before[0]:.1f} before / {load_after[0]:.1f} after (1 min)",
    }


def loop_and_scaling(plan: Plan, repeats: int, say: Callable[[str], None]) -> dict:
    from shared.bench import bus as bus_bench
    from shared.bench import trainer as trainer_bench
    from shared.bench.arms import ArmTask
    from shared.bench.runtime.loadgen import LoadTask
    from shared.bench.runtime.loop import run_loop
    from shared.bench.runtime.scaling import (
        Point,
        max_robots,
        max_robots_within_period,
        measure_point,
    )
    from shared.bench.runtime.task_model import task_model
    from shared.bench.runtime.tick_cost import measure as tick_cost
    from shared.launch.robot_stack import RobotStack
    from shared.robots.icub import cache_dir

    load_before = os.getloadavg()
    started = time.monotonic()

    def say_when(message: str) -> None:
        say(f"[{time.monotonic() - started:5.1f} s] {message}")

    model_path, fit_s = task_model(ARM, cache_dir())
    say_when(
        f"model of the {ARM} task: " + ("cached" if fit_s is None else f"fitted in {fit_s:.1f} s")
    )
    task = ArmTask.of(ARM)
    with (
        tempfile.TemporaryDirectory(prefix="bench-runtime-") as tmp,
        RobotStack(ARM, Path(tmp)) as stack,
    ):
        stack.start_hub()
        say_when("one tick, piece by piece")
        ticks = tick_cost(model_path, repeats, inner=100 if plan.quick else 300, bus=stack.bus)
        say_when(
            f"the loop, one robot: {plan.loop_s:g} s deadline, {plan.loop_s:g} s sleep, "
            f"{plan.event_s:g} s answering on arrival (real-time simulator)"
        )
        stack.start_simulator()
        runs = run_loop(stack, task, model_path, plan.loop_s, plan.event_s)
        stack.stop_target()
        stack.simulator.stop(signal.SIGTERM, 15)
        task_path = stack.work_dir / "loadgen-task.json"
        LoadTask.of_arm(ARM).save(task_path)
        points = []
        for batch in (True, False):
            for n in plan.robots:
                say_when(f"scaling: {n} robots, batching {'on' if batch else 'off'}")
                try:
                    point = measure_point(
                        stack.supervisor,
                        stack.bus,
                        model_path,
                        task_path,
                        ARM,
                        n,
                        batch,
                        plan.scaling_s,
                    )
                except (RuntimeError, OSError, ValueError, KeyError) as error:
                    # A point the machine cannot run is a point that did not hold.
                    point = Point.failed(n, batch, f"{type(error).__name__}: {error}")
                    say_when(f"scaling: {n} robots not measured ({point.error})")
                points.append(point)
    say_when("the bus (attractor bench bus)")
    bus_figures = bus_bench.measure(plan.quick)
    say_when("the trainer (attractor bench trainer)")
    trainer_figures = trainer_bench.measure(plan.trainer_jobs, plan.trainer_healthz_s)
    return {
        "loop": _loop_section(runs, ticks, plan),
        "scaling": {
            "arm": ARM,
            "seconds_per_point": plan.scaling_s,
            "max_robots_at_50hz": max_robots(points, batch=True),
            "max_robots_at_50hz_without_batching": max_robots(points, batch=False),
            "max_robots_compute_p50_under_period": max_robots_within_period(points, True),
            "max_robots_compute_p50_under_period_without_batching": max_robots_within_period(
                points, False
            ),
            "points": [p.as_dict() for p in points],
        },
        "bus": bus_figures,
        "trainer": trainer_figures,
        "model": {"arm": ARM, "file": model_path.name, "fit_s": fit_s},
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": machine(load_before),
        "code": _code_version(),
        "quick": plan.quick,
    }


def _code_version() -> dict:
    from shared.bench.provenance import code_version
    from shared.launch.environment import REPO

    with contextlib.chdir(REPO):  # git runs where the code is
        return code_version()


def _point_cell(p: dict) -> str:
    """A scaling point's compute p50/p99, lateness p99 and missed ticks, or why not."""
    if p.get("error"):
        return f"not measured ({p['error']})"
    if not p["ticks"]:
        return "no tick ran (did not hold)"
    return (
        f"{p['compute_p50_ms']:6.2f}/{p['compute_p99_ms']:6.2f} ms"
        f" {p['lateness_p99_ms']:6.2f} ms {p['missed']:4d}"
    )


def _timer_figures(ticks: dict) -> dict:
    """One timer's tick statistics (seconds) in milliseconds."""
    from shared.bench.runtime.scaling import milliseconds

    return {
        "lateness_p50_ms": milliseconds(ticks.get("lateness_p50_s")),
        "lateness_p99_ms": milliseconds(ticks.get("lateness_p99_s")),
        "lateness_max_ms": milliseconds(ticks.get("lateness_max_s")),
        "compute_p50_ms": milliseconds(ticks.get("compute_p50_s")),
        "compute_p99_ms": milliseconds(ticks.get("compute_p99_s")),
        "missed_ticks": ticks["missed"],
        "ticks": ticks["ticks"],
        "period_mean_ms": milliseconds(ticks.get("period_mean_s")),
    }


def _loop_section(runs: dict, ticks: dict, plan: Plan) -> dict:
    return {
        "arm": ARM,
        "seconds": plan.loop_s,
        **_timer_figures(runs["deadline"]["ticks"]),
        "state_to_command_ms": runs["event"]["state_to_command_ms"],
        "baseline_sleep_timer": _timer_figures(runs["sleep"]["ticks"]),
        "runs": runs,
        "tick_cost": ticks,
    }


def _ratio(baseline: float | None, ours: float | None) -> str:
    if not baseline or not ours:
        return "-"
    return f"{baseline / ours:.1f}x"


def print_tables(result: dict) -> None:
    loop, base = result["loop"], result["loop"]["baseline_sleep_timer"]
    print(f"\nloop, one {loop['arm']} (7 DOF) at 50 Hz, {loop['seconds']:g} s, real-time simulator")
    print(f"  {'':28s} {'deadline timer':>15s} {'time.sleep timer':>17s} {'ratio':>7s}")
    for key, label in LOOP_FIGURES:
        ours, theirs = loop[key], base[key]
        print(
            f"  {label:28s} {fmt(_s(ours)):>15s} {fmt(_s(theirs)):>17s} {_ratio(theirs, ours):>7s}"
        )
    print(f"  {'missed ticks':28s} {loop['missed_ticks']:>15d} {base['missed_ticks']:>17d}")
    print("state to command (simulator's stamp to the command's arrival)")
    for name, label in (
        ("event", "answered on arrival"),
        ("deadline", "deadline timer"),
        ("sleep", "time.sleep timer"),
    ):
        s = loop["runs"][name]["state_to_command_ms"]
        if s.get("count"):
            w = s["p99_per_window"]
            print(
                f"  {label:28s} p50 {s['p50']:6.2f} ms  p99 {s['p99']:6.2f} ms  max "
                f"{s['max']:7.2f} ms  (p99 per 10 s: {w['low']:.2f}..{w['high']:.2f}, "
                f"{s['count']} commands)"
            )
    from shared.bench.runtime.tick_cost import lines

    t = loop["tick_cost"]["arm"]
    print(f"one tick, piece by piece ({t['name']}, {t['dof']} DOF, K={t['K']}; median [range])")
    for line in lines(loop["tick_cost"]):
        print(line)
    scaling = result["scaling"]
    print(
        f"scaling ({scaling['seconds_per_point']:g} s per point; compute p50/p99, lateness p99,"
        f" missed): holds 50 Hz up to {scaling['max_robots_at_50hz']} robots batched,"
        f" {scaling['max_robots_at_50hz_without_batching']} without; median tick within the"
        f" period up to {scaling['max_robots_compute_p50_under_period']} batched,"
        f" {scaling['max_robots_compute_p50_under_period_without_batching']} without"
    )
    by = {(p["robots"], p["batch"]): p for p in scaling["points"]}
    for n in sorted({p["robots"] for p in scaling["points"]}):
        cells = []
        for batch in (True, False):
            p = by.get((n, batch))
            cells.append("-" if p is None else _point_cell(p))
        ratio = (
            _ratio(by[(n, False)]["compute_p50_ms"], by[(n, True)]["compute_p50_ms"])
            if (n, True) in by and (n, False) in by
            else "-"
        )
        print(f"  {n:4d} robots  batched {cells[0]}   one by one {cells[1]}   {ratio}")
    bus, trainer = result["bus"], result["trainer"]
    lat, rec = bus["latency"], bus["recorder"]
    print(
        f"bus: hop p50 {lat['p50_us']:.0f} us, p99 {lat['p99_us']:.0f} us; recorder "
        f"{rec['recorder_msgs_per_s']:.0f} msg/s on disk, lost {rec['lost']}"
    )
    th, hz = trainer["throughput"], trainer["healthz_while_two_jobs_run"]
    idle = trainer["healthz_idle"]
    print(
        f"trainer: {th['jobs_per_minute']} jobs/min; /healthz while two jobs run p50 "
        f"{hz['p50_ms']} ms, p99 {hz['p99_ms']} ms (no job running: p50 {idle['p50_ms']} ms,"
        f" p99 {idle['p99_ms']} ms)"
    )
    print(f"machine: {result['machine']['description']}")


def _s(ms: float | None) -> float | None:
    return None if ms is None else ms / 1e3
