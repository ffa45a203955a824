"""One phase of the soak: `attractor up --scenario circle --record` as a user runs it, on
a bus, trainer port and data folder of its own, for a number of minutes.

The katana follows its task's model (`katana_brick@production`, trained through the
trainer's REST API from the task's demonstrations, as `attractor demo` trains it) towards
a target circling 10 cm around the task's target. Meanwhile this process samples every
service's RSS by pid, and listens to the controller's `LoopHealth` (once a second) and
`ControllerStatus` on the bus. Then `up` is stopped with SIGINT (a Ctrl-C) and the
recording read back. Every failure is caught and reported in the phase's figures.
"""

from __future__ import annotations

import collections
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shared.bench.soak.memory import MemoryTrace
from shared.bench.soak.recording import check_recording
from shared.bus.messages import ControllerStatus, LoopHealth
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.launch.environment import REPO, child_env
from shared.launch.ports import free_endpoint, free_port
from shared.launch.processes import service_pids
from shared.launch.supervisor import Supervisor
from shared.launch.trainer_client import TrainerClient, TrainerError

ROBOT = "katana"
ARM_TASK = "katana"  # shared.bench.arms.ArmTask of the robot: its demonstrations
MODEL = "katana_brick"  # what `up`'s controller follows: NAME@production
FOLLOWING = ("running", "fallback", "converged")  # the arm driven by the model
UP_TIMEOUT_S = 180.0  # deadlines against hangs only
FOLLOW_TIMEOUT_S = 240.0
STOP_TIMEOUT_S = 90.0


class PhaseError(RuntimeError):
    """The phase could not run on: the message says where."""


@dataclass(frozen=True)
class PhasePlan:
    name: str  # "lockstep" or "realtime"
    lockstep: bool
    seconds: float
    warm_up_s: float
    sample_s: float
    progress_s: float


@dataclass
class LoopWatch:
    """The controller's loop as the bus shows it: each second's health, statuses."""

    health: list[tuple[float, LoopHealth]] = field(default_factory=list)
    states: collections.Counter = field(default_factory=collections.Counter)
    last_status: ControllerStatus | None = None
    model: str = ""
    counting: bool = False  # health and states are kept once the soak's window began
    lock: threading.Lock = field(default_factory=threading.Lock)

    def on_health(self, m: LoopHealth) -> None:
        if self.counting:
            with self.lock:
                self.health.append((time.monotonic(), m))

    def on_status(self, m: ControllerStatus) -> None:
        self.last_status = m
        if self.counting:
            with self.lock:
                self.states[m.state] += 1

    def following(self) -> bool:
        s = self.last_status
        return (
            s is not None and bool(self.model) and s.model == self.model and (s.state in FOLLOWING)
        )

    def missed(self) -> int:
        with self.lock:
            return sum(h.missed for _, h in self.health)

    def figures(self) -> dict:
        with self.lock:
            health = [h for _, h in self.health]
            states = dict(self.states)
        ticks = sum(h.ticks for h in health)
        missed = sum(h.missed for h in health)
        p99 = [h.lateness_p99_s for h in health if h.lateness_p99_s is not None]
        p50 = [h.lateness_p50_s for h in health if h.lateness_p50_s is not None]
        top = [h.lateness_max_s for h in health if h.lateness_max_s is not None]
        compute = [h.compute_p99_s for h in health if h.compute_p99_s is not None]
        status = self.last_status.ticks if self.last_status is not None else None
        return {
            "seconds_of_health": len(health),
            "ticks": ticks,
            "missed": missed,
            "missed_share": missed / (ticks + missed) if ticks + missed else None,
            "rate_hz_median": _ms_or(np.median, [h.rate_hz for h in health if h.rate_hz], 1.0),
            "lateness_p50_ms": _ms_or(np.median, p50),
            "lateness_p99_ms": _ms_or(lambda v: np.percentile(v, 99), p99),
            "lateness_p99_median_second_ms": _ms_or(np.median, p99),
            "lateness_p99_worst_second_ms": _ms_or(max, p99),
            "lateness_max_ms": _ms_or(max, top),
            "compute_p99_ms": _ms_or(lambda v: np.percentile(v, 99), compute),
            "seconds_with_a_miss": sum(1 for h in health if h.missed),
            "stale_ticks": sum(h.stale_ticks for h in health),
            "states": states,
            "status_ticks": status.model_dump() if status is not None else None,
        }


def _ms_or(reduce: Callable, values: list[float], scale: float = 1e3) -> float | None:
    return round(float(reduce(values)) * scale, 4) if values else None


def run_phase(plan: PhasePlan, work: Path, say: Callable[[str], None]) -> dict:
    """The phase's figures: memory, loop, recording; `error` when it stopped short."""
    folder = work / plan.name
    folder.mkdir(parents=True, exist_ok=True)
    endpoint = free_endpoint()
    port = free_port()
    recording = folder / f"soak-{plan.name}.mcap"
    argv = ["-m", "shared.cli", "up", "--robot", ROBOT, "--scenario", "circle"]
    argv += ["--record", str(recording), "--trainer-port", str(port)]
    argv += ["--data-dir", str(folder / "trainer"), *(["--lockstep"] if plan.lockstep else [])]
    procs = Supervisor(child_env(endpoint, isolated=True), cwd=REPO, log_dir=folder)
    out: dict = {"seconds_planned": plan.seconds, "lockstep": plan.lockstep, "error": None}
    watch = LoopWatch()
    bus: Bus | None = None
    subscribers: list = []
    memory: MemoryTrace | None = None
    window = (0, 0)
    stopped_ns: int | None = None
    try:
        up = procs.spawn(argv, None, "up")
        _wait(lambda: "attractor is up" in up.log(), UP_TIMEOUT_S, up, "attractor is up")
        memory = MemoryTrace(up.pid)
        memory.sample()
        out["services"] = sorted(service_pids(up.pid))
        bus = Bus.open(BusSettings(connect=[endpoint], hub_fallback=False))
        subscribers = [
            bus.subscribe(bus.keys.controller_health(ROBOT), watch.on_health),
            bus.subscribe(bus.keys.controller_status(ROBOT), watch.on_status),
        ]
        say(f"{plan.name}: up (pid {up.pid}); training {MODEL} through the trainer")
        watch.model, out["training_s"] = _train(f"http://127.0.0.1:{port}")
        out["model"] = watch.model
        _wait(watch.following, FOLLOW_TIMEOUT_S, up, f"the arm following {watch.model}")
        say(f"{plan.name}: the arm follows {watch.model}; soaking {plan.seconds / 60:g} min")
        watch.counting = True
        memory.t0 = time.monotonic()  # the soak's clock: from here
        memory.times_s.clear()
        memory.mb.clear()
        memory.pids.clear()
        window = (time.time_ns(), 0)
        out["seconds"] = _soak(plan, memory, watch, up, say)
        window = (window[0], time.time_ns())
    except (PhaseError, TrainerError, OSError) as exc:
        out["error"] = f"{type(exc).__name__}: {exc}"
        say(f"{plan.name}: {out['error']}")
        window = (window[0], time.time_ns())
    finally:
        for subscriber in subscribers:
            subscriber.undeclare()
        if bus is not None:
            bus.close()
        stopped_ns = time.time_ns()
        out["up_exit_code"], out["deaths"] = _stop(procs)
    if memory is not None:
        out["memory"] = memory.figures(plan.warm_up_s)
        out["samples"] = memory.series()
    out["loop"] = watch.figures()
    say(f"{plan.name}: reading {recording.name} back")
    try:
        out["recording"] = check_recording(recording, ROBOT, window, stopped_ns)
    except Exception as exc:  # a bench never crashes: the point is reported unmeasured
        out["recording"] = {"path": recording.name, "error": repr(exc), "pass": False}
    return out


def _wait(predicate: Callable[[], bool], timeout_s: float, up, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if up.exited():
            raise PhaseError(f"`attractor up` exited ({up.how_it_ended()}) before: {what}")
        if time.monotonic() > deadline:
            raise PhaseError(f"not within {timeout_s:.0f} s: {what}")
        time.sleep(0.2)


def _train(url: str) -> tuple[str, float]:
    """Upload the task's demonstrations, train, alias production; the label and seconds."""
    from shared.bench.arms import LEARN_OPTIONS, ArmTask

    t0 = time.monotonic()
    demos = ArmTask.of(ARM_TASK).local_demos()
    with TrainerClient(url) as trainer:
        dataset = trainer.upload(MODEL, demos)
        job = trainer.wait_job(
            trainer.train(dataset, MODEL, LEARN_OPTIONS.model_dump(mode="json")), 300.0
        )
        trainer.set_alias(MODEL, "production", job["version"])
    return f"{MODEL}@{job['version']}", round(time.monotonic() - t0, 1)


def _soak(plan: PhasePlan, memory: MemoryTrace, watch: LoopWatch, up, say) -> float:
    """Sample until the phase's time is up (or `up` ends); the seconds soaked."""
    t0 = time.monotonic()
    next_progress = plan.progress_s
    while (elapsed := time.monotonic() - t0) < plan.seconds:
        row = memory.sample()
        if up.exited():
            raise PhaseError(f"`attractor up` exited ({up.how_it_ended()}) after {elapsed:.0f} s")
        if elapsed >= next_progress:
            rss = ", ".join(f"{k} {v:.0f}" for k, v in sorted(row.items()) if v is not None)
            say(
                f"{plan.name} {elapsed / 60:5.1f} min: missed ticks {watch.missed()}; RSS MB: {rss}"
            )
            next_progress += plan.progress_s
        time.sleep(max(0.0, min(plan.sample_s, plan.seconds - elapsed)))
    memory.sample()
    return round(time.monotonic() - t0, 1)


def _stop(procs: Supervisor) -> tuple[int | None, list[str]]:
    """Ctrl-C to `up`, as a user stops it; its exit code and the deaths it reported."""
    up = procs.find("up")
    if up is None:
        return None, []
    try:
        if not up.exited():
            up.send_signal(signal.SIGINT)
        code = up.wait(STOP_TIMEOUT_S)
    except Exception:  # still running: ended for sure, reported as no exit code
        procs.kill_all()
        code = None
    deaths = [line.strip() for line in up.log().splitlines() if "SERVICE DIED" in line]
    return code, deaths
