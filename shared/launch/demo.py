"""`attractor demo`: teach, train over HTTP, alias `production`, and watch the robot reach.

The stack is started (or found) first; the controller follows `TASK@production` and loads
the new version on the trainer's ModelEvent; the demo's tracker holds the target where
teaching had it and shifts it once, `shift_after_s` after it starts (just after the alias
moved, so after the motion starts); the robot must reach the shifted target.
"""

from __future__ import annotations

import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np
from pydantic import BaseModel

from shared.bus.mcap_log import read_log
from shared.bus.settings import BusSettings
from shared.cli.paths import UsageError
from shared.launch.checks import check_stack
from shared.launch.environment import child_env
from shared.launch.services import (
    ServiceSpec,
    StackOptions,
    recorder_spec,
    stack_services,
    tracker_spec,
)
from shared.launch.stack import (
    Stack,
    available,
    install_launcher_signals,
    launcher_settings,
    open_launcher_bus,
)
from shared.launch.supervisor import ServiceStartError, Supervisor
from shared.launch.teach import teach
from shared.launch.trainer_client import TrainerClient, TrainerError
from shared.launch.watch import RunWatch

log = logging.getLogger("launch.demo")


class DemoError(RuntimeError):
    """A step of the demo failed; the message names the step."""


class ModelSummary(BaseModel):
    name: str
    version: int
    K: int  # noqa: N815 - the paper's name for the number of components


class RecordingSummary(BaseModel):
    path: str
    messages_per_topic: dict[str, int]


class DemoSummary(BaseModel):
    robot: str
    task: str
    model: ModelSummary
    reached: bool
    final_error_m: float | None
    time_to_target_s: float | None
    target_shifts: int
    ticks: int
    tick_lateness_p99_ms: float | None
    missed_ticks: int
    recording: RecordingSummary | None
    viewer_url: str | None
    lockstep: bool
    seconds: float


@dataclass(frozen=True)
class DemoOptions:
    stack: StackOptions
    shift: tuple[float, float, float] | None = None  # m, world frame; None: see shift_of
    shift_m: float = 0.03
    shift_after_s: float = 1.0  # of the tracker's time, from its start
    reach_timeout_s: float = 30.0
    # Reached: the controller says converged (its own 2 mm), or the hand is this close to
    # the shifted target; a velocity-controlled arm under gravity can settle just outside
    # the controller's tolerance.
    reach_tolerance_m: float = 0.005
    settle_s: float = 1.0  # watched after reaching, for the final error
    train_timeout_s: float = 120.0
    grace_s: float = 5.0


def demo_stages(options: StackOptions) -> tuple[list[ServiceSpec], list[ServiceSpec]]:
    """(before teaching, after training): the controller must not command during teaching,
    and the tracker is the demo's own, started once the controller has the model."""
    specs = {s.command: s for s in stack_services(options)}
    first = [specs["bus"], recorder_spec(options, reuse=False), specs["trainer"]]
    first += [specs["simulator"]] + ([specs["viewer"]] if "viewer" in specs else [])
    return first, [specs["controller"]]


def check_demo(options: DemoOptions) -> None:
    """UsageError for what the demo cannot run with, before any process starts: a robot
    without a task, a task of another robot, and what its services would refuse."""
    o = options.stack
    task = o.task_name
    if task is None:
        raise UsageError(f"--robot {o.robot}: has no task to teach; give --task")
    if _task(task).robot != o.robot:
        raise UsageError(f"--task {task} is the {_task(task).robot}'s, not --robot {o.robot}'s")
    first, after = demo_stages(o)
    check_stack(o, [*first, *after, tracker_spec(o, *_shift_scenario(task, options))])


def run_demo(
    options: DemoOptions, settings: BusSettings, commands: set[str], out: IO[str] | None = None
) -> DemoSummary:
    """The whole demo; DemoError names the step that failed."""
    out = out or sys.stdout
    t0 = time.monotonic()
    o = options.stack
    task = o.task_name
    if task is None:
        raise DemoError(f"robot {o.robot!r} has no task to teach; give --task")
    missing = {"bus", "trainer", "simulator", "tracker", "controller", "teach"} - commands
    if missing:
        raise DemoError(f"this build lacks: {', '.join(sorted(missing))}")
    stop, hurry = install_launcher_signals()
    env = child_env(launcher_settings(settings))
    supervisor = Supervisor(env, out, grace_s=options.grace_s)
    viewer_url = None
    with open_launcher_bus(settings) as bus:
        stack = Stack(supervisor, bus, stop)
        watch = RunWatch(o.robot, o.target)
        subscribers = watch.attach(bus)
        try:
            before, after = demo_stages(o)
            stack.bring_up(available(before, commands))
            viewer_url = stack.url_of("viewer") if o.viewer else None
            if viewer_url:
                out.write(f"\nviewer: {viewer_url}\n\n")
            if stack.is_alive("controller"):
                raise DemoError(
                    "a controller is already running on this bus: it would drive the arm "
                    "while it is taught; run `attractor up --without controller,tracker`, "
                    "or the demo on a bus of its own (--zenoh-connect tcp/127.0.0.1:PORT)"
                )
            # Teaching leaves the arm at its home posture: the motion starts from there.
            demos = teach(o.robot, task, env, stop, o.target)
            # In real time the controller starts up while the model trains; in lock-step
            # it would run the simulation flat out meanwhile (answering with zeros), so
            # it starts after.
            controller = [] if o.lockstep else stack.launch(after)
            model = _train(o.trainer_url, task, demos, options.train_timeout_s)
            stack.wait_ready(controller or stack.launch(after))
            with TrainerClient(o.trainer_url) as trainer:
                trainer.set_alias(model.name, "production", model.version)
            log.info("%s@%d is production", model.name, model.version)
            _wait_for_model(watch, model, options, stop)
            watch.forget_targets()
            stack.bring_up([tracker_spec(o, *_shift_scenario(task, options))])
            reached = _wait_for_reach(watch, model, options, stop)
        except (ServiceStartError, TrainerError) as exc:
            raise DemoError(str(exc)) from None
        finally:
            for subscriber in subscribers:
                subscriber.undeclare()
            supervisor.stop_all(hurry)
    recording = _recording(supervisor, o)
    seconds = time.monotonic() - t0
    return _summary(
        watch, model, reached, recording, viewer_url, o, seconds, options.reach_tolerance_m
    )


def _task(name: str):
    from shared.robots.tasks import get_task

    return get_task(name)


def _target(task: str) -> np.ndarray:
    """Where teaching put the target (the frame the demonstrations were recorded in)."""
    return np.asarray(_task(task).target_position, dtype=float)


def _train(url: str, task: str, demos, timeout_s: float) -> ModelSummary:
    with TrainerClient(url) as trainer:
        dataset = trainer.upload(task, demos)
        log.info("uploaded %d demonstrations as dataset %s", len(demos), dataset)
        job = trainer.wait_job(trainer.train(dataset, task), timeout_s)
        info = trainer.version(task, job["version"])
    if not info["passed"]:
        raise DemoError(f"{task}@{info['version']} did not pass every Table III check")
    log.info("trained %s@%d, K=%d", task, info["version"], info["k"])
    return ModelSummary(name=task, version=info["version"], K=info["k"])


def shift_of(task: str, options: DemoOptions) -> np.ndarray:
    """How the target moves: `options.shift`, or by default `shift_m` away from the side
    the demonstrations come from, so that the hand, now short of the target, is on ground
    they covered (a shift towards the hand would put it past the goal, where no data is)."""
    if options.shift is not None:
        return np.asarray(options.shift, dtype=float)
    approach = np.mean(_task(task).starts, axis=0)
    return -options.shift_m * approach / np.linalg.norm(approach)


def _shift_scenario(task: str, options: DemoOptions) -> tuple[str, ...]:
    """The target where teaching had it, then moved by the shift, `shift_after_s` later.
    (The model's goal is fixed in the target's frame: the brick's release point above the
    container, the hand above the box; a target published at the goal would put the goal
    that much higher, 9.5 cm for the HOAP-3, beyond its reach.)"""
    target = _target(task)
    positions = (target, target + shift_of(task, options))
    return (
        "--scenario",
        "shifts",
        "--positions",
        ";".join(",".join(f"{c:.6f}" for c in p) for p in positions),
        "--times",
        f"0,{options.shift_after_s:g}",
    )


def _wait_for_model(watch: RunWatch, model: ModelSummary, options: DemoOptions, stop) -> None:
    label = f"{model.name}@{model.version}"
    if not watch.wait(
        lambda: watch.first(lambda s: s.model == label) is not None, options.reach_timeout_s, stop
    ):
        raise DemoError(f"the controller did not load {label} from its ModelEvent")
    log.info("the controller has loaded %s", label)


def _at_target(watch: RunWatch, label: str, tolerance_m: float):
    """The first status after the last shift that says the target is reached, or None."""
    if not watch.shift_times:
        return None
    return next(
        (
            s
            for s in watch.statuses
            if s.at > watch.shift_times[-1]
            and s.status.model == label
            and (
                s.status.state == "converged"
                or (s.status.distance_to_target or np.inf) <= tolerance_m
            )
        ),
        None,
    )


def _wait_for_reach(watch: RunWatch, model: ModelSummary, options: DemoOptions, stop) -> bool:
    label = f"{model.name}@{model.version}"
    tolerance = options.reach_tolerance_m
    reached = watch.wait(
        lambda: _at_target(watch, label, tolerance) is not None, options.reach_timeout_s, stop
    )
    if reached:
        stop.wait(options.settle_s)  # the final error once the arm has settled
    return reached


def _recording(supervisor: Supervisor, o: StackOptions) -> RecordingSummary | None:
    running = next((r for r in supervisor.running if r.name == "recorder"), None)
    if running is None or o.record is None or not Path(o.record).exists():
        return None
    _messages, report = read_log(o.record)
    return RecordingSummary(path=str(o.record), messages_per_topic=dict(report.per_topic))


def _summary(
    watch, model, reached, recording, viewer_url, o, seconds, reach_tolerance_m
) -> DemoSummary:
    label = f"{model.name}@{model.version}"
    ours = [s for s in watch.statuses if s.status.model == label]
    last = ours[-1].status if ours else None
    start = next((s.at for s in ours if s.status.state != "idle"), None)
    at_target = _at_target(watch, label, reach_tolerance_m) if reached else None
    end = at_target.at if at_target is not None else None
    ticks = last.ticks if last is not None else None
    return DemoSummary(
        robot=o.robot,
        task=o.task_name or "",
        model=model,
        reached=reached,
        final_error_m=last.distance_to_target if last is not None else None,
        time_to_target_s=round(end - start, 3) if start is not None and end is not None else None,
        target_shifts=watch.target_shifts,
        ticks=ticks.ticks if ticks else 0,
        tick_lateness_p99_ms=(
            round(ticks.lateness_p99_s * 1e3, 3) if ticks and ticks.lateness_p99_s else None
        ),
        missed_ticks=ticks.missed if ticks else 0,
        recording=recording,
        viewer_url=viewer_url,
        lockstep=o.lockstep,
        seconds=round(seconds, 1),
    )


def format_summary(s: DemoSummary) -> str:
    """The summary for people, one fact per line."""
    ok = "REACHED" if s.reached else "NOT REACHED"
    lines = [
        f"demo: {s.robot} / {s.task}: {ok}",
        f"  model        {s.model.name}@{s.model.version}, K={s.model.K}",
        f"  final error  {_mm(s.final_error_m)}",
        f"  to target    {_s(s.time_to_target_s)} (from the motion's start, after "
        f"{s.target_shifts} target shift(s))",
        f"  ticks        {s.ticks}, missed {s.missed_ticks}, lateness p99 "
        f"{_ms(s.tick_lateness_p99_ms)}{' (lock-step)' if s.lockstep else ''}",
    ]
    if s.recording:
        total = sum(s.recording.messages_per_topic.values())
        lines.append(
            f"  recording    {s.recording.path}: {total} messages on "
            f"{len(s.recording.messages_per_topic)} topics"
        )
    if s.viewer_url:
        lines.append(f"  viewer       {s.viewer_url}")
    lines.append(f"  took         {s.seconds:.1f} s")
    return "\n".join(lines)


def _mm(value: float | None) -> str:
    return "-" if value is None else f"{value * 1e3:.2f} mm"


def _s(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f} s"


def _ms(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f} ms"
