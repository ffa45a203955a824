"""Wiring of the simulator: flags, bus topics, and the two timing loops.

Real time: one tick per control period on absolute deadlines (monotonic clock), states
stamped with the wall clock. Lock-step (`--lockstep`): a tick waits for every commander's
answer to the last state (shared.sim.lockstep) and stamps are simulation time.
"""

from __future__ import annotations

import argparse
import logging
import os
import queue
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from shared.cli.boundary import parse_and_run
from shared.cli.bus_options import add_bus_arguments, settings_from_args, setup_logging
from shared.cli.names import ROBOTS, TASK
from shared.cli.parser import Help, Parser, given
from shared.cli.paths import UsageError, check_files, write_json
from shared.cli.values import integer, number
from shared.sim.defaults import DEFAULT_SPACING

if TYPE_CHECKING:
    from shared.bus.lifecycle import ServiceContext
    from shared.bus.session import Bus, Publisher
    from shared.sim.world import World

log = logging.getLogger("services.simulator")

MAX_RATE_HZ = 240
DEFAULT_ROBOT = "kuka_iiwa"  # with neither --robot nor --task
LATE_NS = 100_000_000  # further behind than this (or 5 periods): resynchronise, no burst
REPUBLISH_S = 0.1  # a paused or waiting lock-step tick is re-sent this often (late joiners)
SCENE_PERIOD_S = 1.0  # the scene description's period (robots' bases, objects' shapes)
# Robots' meshes and objects' shapes for Foxglove: they do not change, and the iCub's are
# 2.4 MB, so they go out at the start and then rarely (for a recorder started later).
GEOMETRY_PERIOD_S = 30.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--robot",
        action="extend",  # `--robot a --robot b,c` is [a, b, c]
        type=ROBOTS,
        metavar="NAME[,NAME...]",
        help=Help(
            "robot to simulate, repeatable or comma-separated",
            f"the task's robot with --task, else {DEFAULT_ROBOT}",
        ),
    )
    parser.add_argument(
        "--task", type=TASK, help="add a task's objects: katana_brick, hoap3_box, icub_pingpong"
    )
    parser.add_argument(
        "--scene",
        help="YAML/JSON file with more objects: {objects: [{name, shape, size, position, "
        "orientation, colour, mass}]}",
    )
    parser.add_argument(
        "--spacing",
        type=number(ge=-100, le=100),
        default=DEFAULT_SPACING,
        help="robot i is placed i * SPACING m along y from its catalogue base",
    )
    parser.add_argument(
        "--rate",
        type=integer(ge=1, le=MAX_RATE_HZ),
        help=Help(
            f"state rate, Hz, up to {MAX_RATE_HZ} (physics runs at 240 Hz)",
            owner="shared.sim.schedule:StepSchedule.rate_hz",
        ),
    )
    parser.add_argument(
        "--lockstep",
        action="store_true",
        help="advance one period per answered state, as fast as possible",
    )
    parser.add_argument(
        "--lockstep-timeout",
        type=number(gt=0, le=3600),
        default=1.0,
        help="wall seconds to wait for a commander's answer before it counts as holding",
    )
    parser.add_argument(
        "--command-timeout",
        type=number(gt=0, le=3600),
        default=0.1,
        help="hold a robot whose last command is this old, s (simulation time in lock-step)",
    )
    parser.add_argument(
        "--duration",
        type=number(gt=0),
        help=Help(
            "stop after this many seconds of simulation time (in real time, about as many "
            "wall seconds)",
            "until SIGTERM",
        ),
    )
    parser.add_argument(
        "--no-frames",
        action="store_true",
        help="publish no Foxglove frames, joint states or geometry (for many robots: they "
        "cost about 0.1-0.4 ms a robot a tick)",
    )
    parser.add_argument("--gui", action="store_true", help="PyBullet's GUI (needs a display)")
    parser.add_argument("--json", help="write the run's counts as JSON on exit")
    add_bus_arguments(parser)


@dataclass
class Runner:
    """The service body: the world, its publishers and the inbound event queue."""

    ctx: ServiceContext
    world: World
    lockstep: bool
    duration_s: float | None
    lockstep_timeout_s: float
    command_timeout_ns: int
    frames: bool = True
    events: queue.SimpleQueue = field(default_factory=queue.SimpleQueue)
    stats: dict[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        from shared.bus.ratelog import RateLimitedLog
        from shared.sim.intake import Intake

        bus, keys = self.ctx.bus, self.ctx.bus.keys
        # In lock-step every state must arrive (the controller answers each one).
        lossless = True if self.lockstep else None
        self.intake = Intake(self.world, self.command_timeout_ns)
        self.state_pubs = {
            name: (
                bus.publisher(keys.joint_state(name), lossless=lossless),
                bus.publisher(keys.ee_pose(name), lossless=lossless),
            )
            for name in self.world.robots
        }
        self.object_pubs = {
            name: bus.publisher(keys.object_pose(name), lossless=lossless)
            for name in self.world.objects
        }
        self.clock_pub = bus.publisher(keys.sim_clock())
        self.scene_pub = bus.publisher(keys.sim_scene())
        # The scene description goes out at tick 0 and about once a simulated second.
        self.scene_every = self._ticks(SCENE_PERIOD_S)
        self.geometry_every = self._ticks(GEOMETRY_PERIOD_S)
        self.feed = None
        if self.frames:
            from shared.foxglove.sim_feed import SimFeed

            self.feed = SimFeed(self.world)
            self.transforms_pub = bus.publisher(keys.sim_transforms())
            self.objects_pub = bus.publisher(keys.sim_objects())
            self.joints_pubs = {n: bus.publisher(keys.joints(n)) for n in self.world.robots}
            self.visuals_pubs = {n: bus.publisher(keys.visuals(n)) for n in self.world.robots}
        self.subscribers = []
        for name in self.world.robots:
            self.subscribers.append(self._subscribe_commands(bus, name))
            self.subscribers.append(
                bus.subscribe(
                    keys.perturbation(name),
                    lambda m, n=name: self.events.put(("perturbation", n, m)),
                    on_error=lambda _k, e, n=name: self.events.put(("bad_perturbation", n, e)),
                )
            )
        self.ratelog = RateLimitedLog(log)

    def _ticks(self, period_s: float) -> int:
        return max(1, round(period_s / self.world.schedule.period_s))

    def _subscribe_commands(self, bus: Bus, name: str):
        return bus.subscribe(
            bus.keys.command(name),
            lambda m: self.events.put(("command", name, m)),
            on_error=lambda _k, e: self.events.put(("bad_command", name, e)),
        )

    # -- inbound ---------------------------------------------------------------------

    def handle(self, event: tuple, issued_ns: int, gate=None) -> None:
        """Pass one inbound event on; `issued_ns`: a command's time in this mode's clock."""
        kind, robot, payload = event
        if kind == "command":
            self.intake.command(robot, payload, issued_ns, gate)
        elif kind == "bad_command":
            self.intake.bad_command(robot, payload, gate)
        elif kind == "perturbation":
            self.intake.perturbation(robot, payload)
        else:
            self.intake.bad_perturbation(robot, payload)

    def drain(self, issued_ns: int, gate=None) -> None:
        while True:
            try:
                event = self.events.get_nowait()
            except queue.Empty:
                return
            self.handle(event, issued_ns, gate)

    # -- outbound --------------------------------------------------------------------

    def publish(self, stamp_ns: int) -> list[tuple[Publisher, bytes]]:
        """Send this tick's messages, the robots' states first: a controller answers on
        their arrival, so the frames and poses the recording wants are built after they
        left. Returns every payload of the tick (a lock-step re-send is byte-identical)."""
        states = self.state_payloads(stamp_ns)
        self.send(states)
        rest = self.world_payloads(stamp_ns)
        self.send(rest)
        return states + rest

    def _header_at(self, stamp_ns: int):
        def header(pub: Publisher, frame: str = ""):
            return pub.header(frame).model_copy(update={"stamp_ns": stamp_ns})

        return header

    def state_payloads(self, stamp_ns: int) -> list[tuple[Publisher, bytes]]:
        """What the controllers wait for: the clock (lock-step), joint states, hand poses."""
        from shared.sim import snapshot
        from shared.sim.snapshot import WORLD_FRAME

        header = self._header_at(stamp_ns)
        out: list[tuple[Publisher, object]] = []
        if self.lockstep:
            from shared.bus.messages import SimClock

            clock = SimClock(
                header=header(self.clock_pub),
                sim_time_ns=stamp_ns,
                step=self.world.tick,
                dt_s=self.world.schedule.period_s,
            )
            out.append((self.clock_pub, clock))
        for name, (js_pub, ee_pub) in self.state_pubs.items():
            out.append((js_pub, snapshot.joint_state(self.world, name, header(js_pub))))
            out.append((ee_pub, snapshot.ee_pose(self.world, name, header(ee_pub, WORLD_FRAME))))
        return self.serialised(out)

    def world_payloads(self, stamp_ns: int) -> list[tuple[Publisher, bytes]]:
        """The rest of the tick: objects' poses, the scene now and then, Foxglove's frames
        and joint states."""
        from shared.sim import snapshot
        from shared.sim.snapshot import WORLD_FRAME

        header = self._header_at(stamp_ns)
        out: list[tuple[Publisher, object]] = []
        for name, pub in self.object_pubs.items():
            out.append((pub, snapshot.object_pose(self.world, name, header(pub, WORLD_FRAME))))
        if self.world.tick % self.scene_every == 0:
            scene = snapshot.scene_description(self.world, header(self.scene_pub, WORLD_FRAME))
            out.append((self.scene_pub, scene))
        if self.feed is not None:
            out += self._foxglove(header)
        return self.serialised(out)

    def _foxglove(self, header) -> list[tuple[Publisher, object]]:
        """Frames and joint states, every tick."""
        feed = self.feed
        out: list[tuple[Publisher, object]] = [
            (pub, feed.joint_states(name, header(pub))) for name, pub in self.joints_pubs.items()
        ]
        out.append((self.transforms_pub, feed.transforms(header(self.transforms_pub))))
        return out

    def send_geometry(self, stamp_ns: int) -> None:
        """Robots' meshes and objects' shapes at the start and rarely after; never part of
        a lock-step tick's re-sends (the iCub's are 2.4 MB)."""
        tick = self.world.tick
        # Again one second in: a subscriber whose session had not yet linked up with ours
        # at the start missed the first.
        if self.feed is None or not (tick % self.geometry_every == 0 or tick == self.scene_every):
            return
        header = self._header_at(stamp_ns)
        for name, pub in self.visuals_pubs.items():
            pub.put(self.feed.visuals(name, header(pub)))
        if self.world.objects:
            self.objects_pub.put(self.feed.objects(header(self.objects_pub)))

    @staticmethod
    def serialised(messages: list[tuple[Publisher, object]]) -> list[tuple[Publisher, bytes]]:
        """Each message as the bytes to put (the frame transforms come as bytes already)."""
        return [
            (pub, m if isinstance(m, bytes) else m.model_dump_json().encode())
            for pub, m in messages
        ]

    @staticmethod
    def send(payloads: list[tuple[Publisher, bytes]]) -> None:
        for pub, payload in payloads:
            pub.put_raw(payload)

    # -- loops -----------------------------------------------------------------------

    def run(self) -> None:
        self.ctx.ready()
        started = time.perf_counter()
        if self.lockstep:
            self.run_lockstep()
        else:
            self.run_realtime()
        wall = time.perf_counter() - started
        self.stats.update(
            ticks=self.world.tick,
            physics_steps=self.world.steps,
            sim_time_s=self.world.time_ns / 1e9,
            wall_s=wall,
            steps_per_s=self.world.steps / wall if wall > 0 else None,
            velocity_caps=self.world.counters.velocity_caps,
            perturbations=self.intake.perturbations,
            commands=self.intake.counts(),
        )
        log.info(
            "simulated %.3f s in %.3f s wall (%d ticks, %d physics steps)",
            self.world.time_ns / 1e9,
            wall,
            self.world.tick,
            self.world.steps,
        )

    def _done(self) -> bool:
        return self.duration_s is not None and self.world.time_ns >= self.duration_s * 1e9

    def run_realtime(self) -> None:
        period_ns = round(self.world.schedule.period_s * 1e9)
        start = time.monotonic_ns()
        self.publish(time.time_ns())
        self.send_geometry(time.time_ns())
        late_ticks = 0
        while not self.ctx.stop.is_set():
            deadline = start + (self.world.tick + 1) * period_ns
            while (remaining := deadline - time.monotonic_ns()) > 0:
                try:
                    event = self.events.get(timeout=remaining / 1e9)
                except queue.Empty:
                    break
                self.handle(event, time.monotonic_ns())
            now = time.monotonic_ns()
            self.intake.apply(now)
            self.world.advance()
            self.publish(time.time_ns())
            self.send_geometry(time.time_ns())
            if now - deadline > max(5 * period_ns, LATE_NS):
                # Far behind (a stalled machine): start counting again from now rather
                # than running a burst of ticks to catch up.
                late_ticks += 1
                start = now - self.world.tick * period_ns
                self.ratelog.warning(
                    "late",
                    "more than %.0f ms behind real time; resynchronised (%d times)",
                    max(5 * period_ns, LATE_NS) / 1e6,
                    late_ticks,
                )
            if self._done():
                return

    def run_lockstep(self) -> None:
        from shared.sim.lockstep import Lockstep

        gate = Lockstep(self.world.robots)
        timeout_ns = round(self.lockstep_timeout_s * 1e9)
        while not self.ctx.stop.is_set():
            stamp = self.world.time_ns
            payloads = self.publish(stamp)
            self.send_geometry(stamp)
            gate.begin(stamp)
            if not self._wait_for_answers(gate, payloads, stamp, timeout_ns):
                return
            self.intake.apply(stamp)
            self.world.advance()
            if self._done():
                self.publish(self.world.time_ns)
                return

    def _wait_for_answers(self, gate, payloads, stamp: int, timeout_ns: int) -> bool:
        """Until every commander answered tick `stamp`; False when asked to stop."""
        deadline = None
        sent = time.monotonic()
        while not gate.complete:
            if self.ctx.stop.is_set():
                return False
            now = time.monotonic_ns()
            if not gate.paused:
                deadline = deadline or now + timeout_ns
                if now >= deadline:
                    late = gate.give_up()
                    log.warning(
                        "lock-step: no answer to t=%.3f s from %s within %.1f s; holding it",
                        stamp / 1e9,
                        ", ".join(sorted(late)),
                        timeout_ns / 1e9,
                    )
                    deadline = None
                    if not gate.paused:
                        return True
                    continue
            else:
                deadline = None
            try:
                event = self.events.get(timeout=0.02)
            except queue.Empty:
                event = None
            if event is not None:
                self.handle(event, stamp, gate)
            if time.monotonic() - sent >= REPUBLISH_S:
                self.send(payloads)
                sent = time.monotonic()
        self.drain(stamp, gate)
        return True


def run(args: argparse.Namespace) -> int:
    from shared.bus.lifecycle import run_service
    from shared.robots.catalogue import get_robot
    from shared.sim.scene import scene_objects, task_robot
    from shared.sim.schedule import StepSchedule
    from shared.sim.world import World

    setup_logging(args.log_level)
    # Files and the bus settings first: nothing is built on input that cannot be used.
    check_files({"--scene": args.scene}, {"--json": args.json})
    settings = settings_from_args(args)
    if args.gui and not os.environ.get("DISPLAY"):
        raise UsageError("--gui needs a display (DISPLAY is not set); run without --gui")
    names = list(args.robot or [])  # ATTRACTOR_ROBOT=a,b is --robot a --robot b
    if not names:  # a task alone brings its own robot
        names = [task_robot(args.task) if args.task else DEFAULT_ROBOT]
    schedule = StepSchedule(**given(rate_hz=args.rate))
    specs = [get_robot(n) for n in names]  # a URDF that does not read: URDFError, exit 2
    scene = Path(args.scene) if args.scene else None
    objects = scene_objects(args.task, scene, specs, args.spacing)  # SceneError, exit 2
    world = World(specs, schedule, objects, args.spacing, gui=args.gui)
    for name, robot in world.robots.items():
        log.info("robot %s (%d joints) at base %s", name, robot.spec.dof, robot.base_position)
    stats: dict[str, object] = {}

    def body(ctx: ServiceContext) -> None:
        runner = Runner(
            ctx,
            world,
            lockstep=args.lockstep,
            duration_s=args.duration,
            lockstep_timeout_s=args.lockstep_timeout,
            command_timeout_ns=round(args.command_timeout * 1e9),
            frames=not args.no_frames,
            stats=stats,
        )
        runner.run()

    try:
        code = run_service("simulator", body, settings, ready_at_start=False)
    finally:
        world.close()
    if args.json and stats:
        write_json(args.json, stats)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    parser = Parser(
        prog="python -m services.simulator", description="Simulate robots on the bus (PyBullet)."
    )
    add_arguments(parser)
    return parse_and_run(parser, run, argv)
