"""A load generator for the controller: joint states of N robots at 50 Hz from one
process, each robot's target pose, and the state-to-command latency of the answers.

Robot i (bus name `r{i:03d}`, a catalogue arm) replays a demonstration's joint path of
the arm's task back and forth (so its state keeps changing and its end effector stays in
the model's region, short of the goal: the controller drives every robot every tick),
phase-shifted per robot. Its target is the task's target moved i * spacing along y, as
the controller places robot i's base. States are published on absolute deadlines and
stamped with the wall clock; each command's arrival minus the stamp of the state it
answers is one latency sample.

Helper role, run by `attractor bench runtime`:
`python -m shared.bench.runtime.loadgen --task TASK.json --robots N --out OUT.json`
(until SIGTERM; the task file, a `LoadTask`, is written once by the bench, so that the
generator starts in about a second without the learning core's imports).
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shared.files import write_json

REACH = 0.8  # replay this share of each path: the last part converges (no work to do)


def robot_name(i: int) -> str:
    return f"r{i:03d}"


def target_name(i: int) -> str:
    return f"t{i:03d}"


@dataclass(frozen=True)
class Replay:
    """Robot i's joint positions at tick k: its path walked forth and back."""

    paths: list[np.ndarray]  # each (T, dof)
    phase_ticks: int = 7

    def __post_init__(self) -> None:
        if not self.paths or any(len(p) < 2 for p in self.paths):
            raise ValueError("every path needs at least two postures")

    def q(self, robot: int, tick: int) -> np.ndarray:
        path = self.paths[robot % len(self.paths)]
        n = max(2, int(len(path) * REACH))
        k = (tick + robot * self.phase_ticks) % (2 * (n - 1))
        return path[k if k < n else 2 * (n - 1) - k]


def controller_args(arm: str, robots: int) -> list[str]:
    """The controller's `--robot KIND:NAME --target NAME` for each of `robots` arms."""
    args = []
    for i in range(robots):
        args += ["--robot", f"{arm}:{robot_name(i)}", "--target", target_name(i)]
    return args


def state_payload(names_json: str, q: np.ndarray, stamp_ns: int, seq: int) -> bytes:
    """A `JointState`'s JSON, written directly: the generator must cost far less per state
    than the controller it loads (pydantic's encoder would double its share of the CPU)."""
    return (
        f'{{"header":{{"stamp_ns":{stamp_ns},"seq":{seq},"frame_id":""}},'
        f'"names":{names_json},"position":{json.dumps(q.tolist())},"velocity":[]}}'
    ).encode()


class Latencies:
    """Arrival minus answered state stamp per command, written from Zenoh's threads."""

    def __init__(self) -> None:
        self.samples_ns: list[int] = []
        self._lock = threading.Lock()

    def on_payload(self, payload: bytes, arrived_ns: int) -> None:
        stamp = json.loads(payload)["state_stamp_ns"]
        with self._lock:
            self.samples_ns.append(arrived_ns - stamp)


@dataclass(frozen=True)
class LoadTask:
    """What the generator replays: an arm's joint names, joint paths and target pose."""

    joint_names: list[str]
    paths: list[np.ndarray]
    target_position: np.ndarray  # robot 0's target; robot i's is moved i * spacing along y
    target_orientation: np.ndarray  # xyzw

    def save(self, path: Path) -> None:
        data = {
            "joint_names": self.joint_names,
            "paths": [p.tolist() for p in self.paths],
            "target_position": self.target_position.tolist(),
            "target_orientation": self.target_orientation.tolist(),
        }
        write_json(path, data, indent=None, newline=False)

    @classmethod
    def load(cls, path: Path) -> LoadTask:
        data = json.loads(path.read_text())
        return cls(
            data["joint_names"],
            [np.array(p, dtype=float) for p in data["paths"]],
            np.array(data["target_position"], dtype=float),
            np.array(data["target_orientation"], dtype=float),
        )

    @classmethod
    def of_arm(cls, arm: str) -> LoadTask:
        from shared.bench.arms import ArmTask

        task = ArmTask.of(arm)
        return cls(
            list(task.spec.joint_names),
            task.paths,
            task.target,
            np.array(task.task.target_orientation, dtype=float),
        )

    def target(self, robot: int, spacing: float) -> np.ndarray:
        return self.target_position + np.array([0.0, robot * spacing, 0.0])


def run(task: LoadTask, robots: int, rate_hz: float, spacing: float, out: Path) -> int:
    from shared.bus.lifecycle import ServiceContext, run_service
    from shared.bus.messages import Pose, Quaternion, TargetPose, Vector3

    replay = Replay(task.paths)
    names = json.dumps(task.joint_names)
    latencies = Latencies()
    counts = {"states": 0, "late_ticks": 0}

    def targets(ctx: ServiceContext) -> None:
        pubs = [ctx.bus.publisher(ctx.bus.keys.target_pose(target_name(i))) for i in range(robots)]
        qx, qy, qz, qw = (float(v) for v in task.target_orientation)
        while not ctx.stop.is_set():
            for i, pub in enumerate(pubs):
                x, y, z = (float(v) for v in task.target(i, spacing))
                pose = Pose(
                    position=Vector3(x=x, y=y, z=z),
                    orientation=Quaternion(x=qx, y=qy, z=qz, w=qw),
                )
                pub.put(TargetPose(header=pub.header("world"), pose=pose))
            ctx.stop.wait(0.5)

    def body(ctx: ServiceContext) -> None:
        bus = ctx.bus
        pubs = [bus.publisher(bus.keys.joint_state(robot_name(i))) for i in range(robots)]
        subscriber = bus.subscribe_raw(
            bus.keys.key("robots/*/command"),  # every robot: one subscriber
            lambda s: latencies.on_payload(s.payload.to_bytes(), time.time_ns()),
        )
        target_thread = threading.Thread(target=targets, args=(ctx,), daemon=True)
        target_thread.start()
        ctx.ready()
        period, start, tick = 1.0 / rate_hz, time.monotonic(), 0
        while not ctx.stop.is_set():
            for i, pub in enumerate(pubs):
                pub.put_raw(state_payload(names, replay.q(i, tick), time.time_ns(), tick))
                counts["states"] += 1
            tick += 1
            remaining = start + tick * period - time.monotonic()
            if remaining < 0:
                counts["late_ticks"] += 1
            elif ctx.stop.wait(remaining):
                break
        subscriber.undeclare()
        target_thread.join(2.0)
        write_json(
            out, {**counts, "latencies_ns": latencies.samples_ns}, indent=None, newline=False
        )

    return run_service("bench-loadgen", body, ready_at_start=False)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m shared.bench.runtime.loadgen", description=__doc__
    )
    parser.add_argument("--task", type=Path, required=True, help="a LoadTask JSON file")
    parser.add_argument("--robots", type=int, required=True)
    parser.add_argument("--rate", type=float, default=50.0)
    parser.add_argument("--spacing", type=float, default=1.5)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    return run(LoadTask.load(args.task), args.robots, args.rate, args.spacing, args.out)


if __name__ == "__main__":
    sys.exit(main())
