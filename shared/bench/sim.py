"""`attractor bench sim`: simulator steps per second per robot, and the camera's error.

- physics only: `World.advance()` in this process (240 Hz physics, the velocity motors,
  the velocity cap), one robot, a joint-space wave as the command;
- with publishing: the simulator service in lock-step (real process, real Zenoh hub),
  this process answering every state at once as a controller would; steps/s counted on
  the commander's side from the first answered state to the last;
- the camera: a ping-pong ball (r = 2 cm) at random places 0.5, 1 and 1.5 m from the
  camera, error of the located centre and time per frame (render + find + locate).
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from shared.cli.parser import Help
from shared.files import write_json

WINDOW = 50  # ticks per timed window; the machine is shared, so the best and the median
# window are reported (the best is the closest to an idle machine)


def _rates(window_s: list[float], steps_per_window: float) -> dict[str, float]:
    rates = sorted(steps_per_window / w for w in window_s)
    return {"best": rates[-1], "median": rates[len(rates) // 2]}


def physics_only(name: str, ticks: int) -> dict[str, object]:
    from shared.bus.messages import Header
    from shared.robots.catalogue import get_robot
    from shared.sim import snapshot
    from shared.sim.world import World

    spec = get_robot(name)
    windows, messages = [], []
    with World([spec]) as world:
        phase = np.arange(spec.dof)
        header = Header(stamp_ns=0)
        for start in range(0, ticks, WINDOW):
            t0 = time.perf_counter()
            for k in range(start, start + WINDOW):
                world.command(name, 3.0 * np.sin(0.05 * k + phase))
                world.advance()
            windows.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            snapshot.joint_state(world, name, header).model_dump_json()
            snapshot.ee_pose(world, name, header).model_dump_json()
            messages.append(time.perf_counter() - t0)
    steps = world.steps / len(windows)
    return {
        "physics_steps_per_s": _rates(windows, steps),
        "tick_messages_us": 1e6 * float(np.median(messages)),
    }


def with_publishing(name: str, ticks: int, workdir: Path) -> dict[str, float]:
    """Lock-step service and a commander here; steps/s as the commander sees them."""
    from shared.bus.lifecycle import wait_for_services
    from shared.bus.messages import JointVelocityCommand
    from shared.bus.session import Bus
    from shared.bus.settings import BusSettings
    from shared.launch.environment import REPO, child_env
    from shared.launch.ports import free_endpoint
    from shared.launch.supervisor import Supervisor
    from shared.sim.schedule import StepSchedule

    endpoint = free_endpoint()
    supervisor = Supervisor(child_env(endpoint, isolated=True), cwd=REPO, log_dir=workdir)
    try:
        supervisor.spawn(["-m", "shared.cli", "bus"], None, f"hub-{name}")
        with Bus.open(BusSettings(connect=[endpoint], hub_fallback=False)) as bus:
            states = bus.inbox(bus.keys.joint_state(name))
            command = bus.publisher(bus.keys.command(name))
            simulator = ["-m", "services.simulator", "--robot", name, "--lockstep"]
            supervisor.spawn(simulator, None, f"sim-{name}")
            if not wait_for_services(bus, ["simulator"], timeout_s=60):
                raise RuntimeError(supervisor.log(f"sim-{name}")[-2000:])
            last, answered, windows, t0 = -1, 0, [], None
            while answered <= ticks:
                state = states.get(timeout=10)
                if state is None:
                    raise RuntimeError(f"{name}: no state after {answered} ticks")
                if state.header.stamp_ns <= last:
                    continue  # a re-sent tick
                last = state.header.stamp_ns
                now = time.perf_counter()
                if t0 is not None and answered % WINDOW == 0:
                    windows.append(now - t0)
                if answered % WINDOW == 0:
                    t0 = now
                velocities = [0.5 * math.sin(last / 1e9 + j) for j in range(len(state.names))]
                command.put(
                    JointVelocityCommand(
                        header=command.header(),
                        names=state.names,
                        velocities=velocities,
                        state_stamp_ns=last,
                    )
                )
                answered += 1
    finally:
        supervisor.stop_all()  # SIGTERM, SIGKILL after 5 s
    steps = StepSchedule().steps_at(ticks) / ticks * WINDOW
    return {
        "lockstep_steps_per_s": _rates(windows, steps),
        "lockstep_ticks_per_s": _rates(windows, WINDOW),
    }


def camera_error(frames: int) -> dict[str, dict[str, float]]:
    from shared.robots.scene import SceneObject
    from shared.targets.camera import PinholeCamera
    from shared.targets.camera_tracker import CameraTracker

    ball = SceneObject(
        name="ball", shape="sphere", size=(0.02,), position=(0.0, 0.0, 0.8), colour=(1, 0.5, 0, 1)
    )
    rng = np.random.default_rng(0)
    out = {}
    for distance in (0.5, 1.0, 1.5):
        camera = PinholeCamera(position=(0.0, -distance, 0.8), target=(0.0, 0.0, 0.8))
        tracker = CameraTracker([ball], "ball", camera)
        errors, times = [], []
        try:
            for _ in range(frames):
                # anywhere in the middle two-thirds of the image, +-5 cm in depth
                half = distance * math.tan(math.radians(30)) * 2 / 3
                where = np.array([0.0, 0.0, 0.8]) + rng.uniform(-1, 1, 3) * [
                    half * 4 / 3,
                    0.05,
                    half,
                ]
                t0 = time.perf_counter()
                estimate = tracker.measure(where)
                times.append(time.perf_counter() - t0)
                errors.append(float(np.linalg.norm(estimate - where)))
        finally:
            tracker.close()
        out[f"{distance:g} m"] = {
            "mean_error_mm": 1e3 * float(np.mean(errors)),
            "max_error_mm": 1e3 * float(np.max(errors)),
            "frame_ms": 1e3 * float(np.median(times)),
        }
    return out


def run(args: argparse.Namespace) -> int:
    from shared.bench.provenance import code_version
    from shared.robots.catalogue import robot_names

    ticks = 250 if args.quick else 2500
    robots = args.robots.split(",") if args.robots else robot_names()
    result: dict[str, object] = {"code": code_version(), "ticks": ticks, "robots": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for name in robots:
            figures = physics_only(name, ticks)
            figures.update(with_publishing(name, ticks, Path(tmp)))
            result["robots"][name] = figures
            physics, service = figures["physics_steps_per_s"], figures["lockstep_steps_per_s"]
            print(
                f"{name:10s} physics only {physics['best']:6.0f} steps/s best, "
                f"{physics['median']:6.0f} median; lock-step service {service['best']:5.0f} "
                f"best, {service['median']:5.0f} median "
                f"({figures['lockstep_ticks_per_s']['median']:4.0f} ticks/s); one tick's "
                f"messages {figures['tick_messages_us']:3.0f} us"
            )
    result["camera"] = camera_error(20 if args.quick else 100)
    for distance, figures in result["camera"].items():
        print(
            f"camera, ball at {distance}: error mean {figures['mean_error_mm']:.1f} mm, "
            f"max {figures['max_error_mm']:.1f} mm; {figures['frame_ms']:.1f} ms per frame"
        )
    if args.json:
        write_json(args.json, result, indent=2, newline=False)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("sim", help="simulator steps/s per robot, camera error")
    parser.add_argument("--quick", action="store_true", help="a short run, same output")
    parser.add_argument("--robots", help=Help("comma-separated", "all"))
    parser.add_argument("--json", help="write the figures as JSON")
    parser.set_defaults(handler=run)
