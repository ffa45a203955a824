"""Many robots in one controller process: N simulated arms' joint states at 50 Hz from
the load generator (`shared.bench.runtime.loadgen`, its own process), one controller serving all N
(`--robot icub:r000 --target t000 ...`, one model file, 50 Hz deadline timer), with
GMR batched across the robots (the controller's default) and with `--no-batch` (one
evaluation per robot, the baseline). Per point: compute per tick, lateness, missed
ticks (the controller's statistics) and state-to-command latency (the generator's).
"""

from __future__ import annotations

import json
import signal
import time
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from shared.bench.runtime.loadgen import controller_args
from shared.bench.spread import percentiles

LATENESS_GOAL_S = 1e-3  # p99 lateness under 1 ms and no missed tick: "holds 50 Hz"


@dataclass(frozen=True)
class Point:
    """One run's figures; a figure is None where the run counted no tick, and `error`
    says why a run could not be measured at all (the point did not hold)."""

    robots: int
    batch: bool
    ticks: int
    missed: int
    compute_p50_ms: float | None
    compute_p99_ms: float | None
    lateness_p99_ms: float | None
    period_mean_ms: float | None
    running: int  # robots the controller was driving at the end (state `running`)
    state_to_command_ms: dict
    states_published: int
    generator_late_ticks: int
    modes: dict[str, int] = field(default_factory=dict)  # robots per state at the end
    error: str | None = None

    @classmethod
    def failed(cls, robots: int, batch: bool, error: str) -> Point:
        return cls(robots, batch, 0, 0, None, None, None, None, 0, {"count": 0}, 0, 0, {}, error)

    @property
    def missed_share(self) -> float:
        """Of the ticks the 50 Hz schedule had, the share that did not run (all of them
        when none ran)."""
        if self.ticks == 0:
            return 1.0
        return self.missed / (self.ticks + self.missed)

    @property
    def holds_50hz(self) -> bool:
        return (
            self.ticks > 0
            and self.missed == 0
            and self.lateness_p99_ms is not None
            and self.lateness_p99_ms < LATENESS_GOAL_S * 1e3
        )

    def as_dict(self) -> dict:
        return {**asdict(self), "holds_50hz": self.holds_50hz, "missed_share": self.missed_share}


def max_robots(points: list[Point], batch: bool = True) -> int:
    """The most robots of the runs that held 50 Hz (0: none did), batched or not."""
    held = [p.robots for p in points if p.batch == batch and p.holds_50hz]
    return max(held, default=0)


def max_robots_within_period(points: list[Point], batch: bool = True) -> int:
    """The most robots whose median tick fits in the period (what the CPU allows, the
    tails aside: on a shared machine the tails are mostly the other processes')."""
    fit = [
        p.robots
        for p in points
        if p.batch == batch and p.compute_p50_ms is not None and p.compute_p50_ms < 20.0
    ]
    return max(fit, default=0)


def measure_point(
    supervisor,
    bus,
    model_path: Path,
    task_path: Path,
    arm: str,
    robots: int,
    batch: bool,
    seconds: float,
) -> Point:
    """One point: a load generator and a controller for `robots` robots, started by the
    stack's `supervisor` (in its environment, their files in its log_dir)."""
    from shared.bus.lifecycle import wait_for_services

    tag = f"{robots}-{'batch' if batch else 'nobatch'}"
    load_out = supervisor.log_dir / f"loadgen-{tag}.json"
    status_out = supervisor.log_dir / f"controller-{tag}.json"
    generator = supervisor.spawn(
        ["-m", "shared.bench.runtime.loadgen", "--task", str(task_path), "--robots", str(robots)]
        + ["--out", str(load_out)],
        None,
        f"loadgen-{tag}",
    )
    try:
        if not wait_for_services(bus, ["bench-loadgen"], timeout_s=60):
            raise RuntimeError(
                f"the load generator did not come up: {supervisor.log(f'loadgen-{tag}')}"
            )
        command = ["-m", "shared.cli", "controller", "--model-file", str(model_path)]
        command += controller_args(arm, robots) + ["--duration", str(seconds)]
        command += ["--json", str(status_out)] + ([] if batch else ["--no-batch"])
        controller = supervisor.spawn(command, None, f"controller-{tag}")
        controller.wait(seconds + 120)
    finally:
        if generator.poll() is None:
            generator.stop(signal.SIGTERM, 30)
    if not status_out.exists():
        raise RuntimeError(f"the controller wrote no status: {supervisor.log(f'controller-{tag}')}")
    statuses = json.loads(status_out.read_text())
    load = json.loads(load_out.read_text())
    ticks = next(iter(statuses.values()))["ticks"]
    _wait_gone(bus, "bench-loadgen")
    return Point(
        robots=robots,
        batch=batch,
        ticks=ticks["ticks"],
        missed=ticks["missed"],
        compute_p50_ms=milliseconds(ticks.get("compute_p50_s")),
        compute_p99_ms=milliseconds(ticks.get("compute_p99_s")),
        lateness_p99_ms=milliseconds(ticks.get("lateness_p99_s")),
        period_mean_ms=milliseconds(ticks.get("period_mean_s")),
        running=sum(s["state"] == "running" for s in statuses.values()),
        state_to_command_ms=percentiles(load["latencies_ns"], 1e-6),
        states_published=load["states"],
        generator_late_ticks=load["late_ticks"],
        modes=dict(Counter(s["state"] for s in statuses.values())),
    )


def milliseconds(seconds: float | None) -> float | None:
    """Milliseconds; None where the controller counted no tick to take a figure from."""
    return None if seconds is None else seconds * 1e3


def _wait_gone(bus, service: str, timeout_s: float = 5.0) -> None:
    """Until the service's liveliness token is gone (the next run waits for a new one)."""
    from shared.bus.lifecycle import alive_services

    deadline = time.monotonic() + timeout_s
    while service in alive_services(bus, timeout_s=0.3) and time.monotonic() < deadline:
        time.sleep(0.05)


def plot(points: list[Point], path: Path, title: str) -> None:
    """Compute per tick and lateness p99 against the number of robots, batched or not."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(13, 4))
    for batch, marker, colour in ((True, "o", "tab:blue"), (False, "s", "tab:orange")):
        rows = sorted(
            (p for p in points if p.batch == batch and p.ticks > 0), key=lambda p: p.robots
        )
        if not rows:
            continue
        n = np.array([p.robots for p in rows])
        label = "batched GMR (ours)" if batch else "one GMR per robot (baseline)"
        p50 = [p.compute_p50_ms for p in rows]
        p99 = [p.compute_p99_ms for p in rows]
        left.plot(n, p50, marker + "-", color=colour, label=f"{label}, p50")
        left.plot(n, p99, marker + ":", color=colour, alpha=0.5, label=f"{label}, p99")
        missed = [100 * p.missed_share for p in rows]
        middle.plot(n, missed, marker + "-", color=colour, label=label)
        lateness = [max(p.lateness_p99_ms, 1e-3) for p in rows]
        right.plot(n, lateness, marker + "-", color=colour, label=label)
    left.axhline(20.0, color="k", lw=0.8, ls=":", label="50 Hz period")
    right.axhline(1.0, color="r", lw=0.8, ls=":", label="goal: 1 ms")
    axis = "robots in one controller"
    left.set(xlabel=axis, ylabel="compute per tick (ms)", xscale="log", yscale="log")
    middle.set(xlabel=axis, ylabel="missed ticks (% of the 50 Hz schedule)", xscale="log")
    right.set(xlabel=axis, ylabel="lateness p99 (ms)", xscale="log", yscale="log")
    for ax in (left, middle, right):
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
