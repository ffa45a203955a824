"""Wiring of the tracker: flags, a clock (wall or the simulator's), and a source.

Each tick (50 Hz of the chosen clock) the source gives a position: the scenario's at the
scenario time, or the camera's estimate of the ball. It is published on
`targets/{target}/pose` once the latency has passed, stamped with the time it describes
(simulation time with `--clock sim`).
"""

from __future__ import annotations

import argparse
import logging
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from shared.bus.defaults import DEFAULT_TARGET
from shared.cli.boundary import parse_and_run
from shared.cli.bus_options import add_bus_arguments, settings_from_args, setup_logging
from shared.cli.names import TASK
from shared.cli.parser import Help, Parser, given
from shared.cli.paths import check_files, write_json
from shared.cli.values import (
    bus_name,
    dimensions,
    integer,
    number,
    vector,
    vector_of,
    vectors_of,
)

if TYPE_CHECKING:
    import numpy as np

    from shared.bus.lifecycle import ServiceContext
    from shared.targets.scenario import ScenarioBase

log = logging.getLogger("services.tracker")

CAMERA = "shared.targets.camera:PinholeCamera"  # the owners of the camera flags' defaults
CAMERA_TRACKER = "shared.targets.camera_tracker:CameraTracker"

POSITION = vector_of(3)
SCENARIO_FLAGS = {
    # flag -> (scenario field, type, metavar): each given flag overrides the kind's default
    "--position": ("position", POSITION, "X,Y,Z"),
    "--positions": ("positions", vectors_of(3), "X,Y,Z;X,Y,Z;..."),
    "--times": ("times", vector, "T1,T2,..."),
    "--start": ("start", POSITION, "X,Y,Z"),
    "--end": ("end", POSITION, "X,Y,Z"),
    "--center": ("center", POSITION, "X,Y,Z"),
    "--normal": ("normal", POSITION, "X,Y,Z"),
    "--radius": ("radius", number(gt=0), None),
    "--speed": ("speed", number(gt=0), None),
    "--sigma": ("sigma", number(gt=0), None),
    "--seed": ("seed", integer(ge=0, le=2**63 - 1), None),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--scenario",
        default="static",
        help="static | shifts | line | circle | random-walk, or a YAML/JSON scenario file",
    )
    parser.add_argument("--target", type=bus_name, default=DEFAULT_TARGET, help="target name")
    parser.add_argument("--rate", type=number(gt=0, le=1000), default=50.0, help="Hz")
    parser.add_argument(
        "--clock",
        choices=["wall", "sim"],
        default="wall",
        help="scenario time from the wall clock, or from the simulator's sim/clock (lock-step)",
    )
    group = parser.add_argument_group("scenario options (override the kind's defaults)")
    for flag, (name, kind, metavar) in SCENARIO_FLAGS.items():
        group.add_argument(
            flag, type=kind, metavar=metavar, help=Help(f"scenario {name}", "the kind's")
        )
    cam = parser.add_argument_group("camera source")
    cam.add_argument(
        "--source",
        choices=["scenario", "camera"],
        default="scenario",
        help="scripted positions, or a simulated camera finding the ball",
    )
    parser.add_argument(
        "--task",
        type=TASK,
        help="a task: scenarios centre on its target; the camera builds its objects",
    )
    cam.add_argument("--scene", help="scene file (as simulator)")
    cam.add_argument("--ball", default="ball", help="ball object")
    cam.add_argument(
        "--camera-position",
        type=POSITION,
        metavar="X,Y,Z",
        help=Help("camera position", "1 m off the ball"),
    )
    cam.add_argument(
        "--camera-target", type=POSITION, metavar="X,Y,Z", help=Help("looked at", "the ball")
    )
    cam.add_argument(
        "--camera-fov",
        type=number(gt=0, lt=180),
        help=Help("vertical, degrees", owner=f"{CAMERA}.fov_deg"),
    )
    cam.add_argument(
        "--camera-size",
        type=dimensions(least=8, most=4096),
        metavar="WIDTHxHEIGHT",
        help=Help("pixels", default_camera_size),
    )
    cam.add_argument(
        "--noise",
        type=number(ge=0, le=10),
        help=Help("measurement noise std, m", owner=f"{CAMERA_TRACKER}.noise_m"),
    )
    cam.add_argument(
        "--latency", type=number(ge=0, le=60), default=0.0, help="measurement latency, s"
    )
    cam.add_argument(
        "--noise-seed",
        type=integer(ge=0, le=2**63 - 1),
        help=Help("seed of the noise", owner=f"{CAMERA_TRACKER}.random_state"),
    )
    parser.add_argument(
        "--duration", type=number(gt=0), help=Help("stop after, s", "until SIGTERM")
    )
    parser.add_argument("--json", help="write the run's counts as JSON on exit")
    add_bus_arguments(parser)


def default_camera_size() -> str:
    """PinholeCamera's WIDTHxHEIGHT (imported only when asked: PyBullet)."""
    from shared.cli.parser import owner_default

    return f"{owner_default(f'{CAMERA}.width')}x{owner_default(f'{CAMERA}.height')}"


def build_scenario(args: argparse.Namespace) -> ScenarioBase:
    from shared.sim.scene import task_target
    from shared.targets.loading import (
        DEFAULT_CENTRE,
        ScenarioError,
        load_scenario,
        scenario_file,
        scenario_from_options,
    )

    given = {}
    for flag, (name, _kind, _metavar) in SCENARIO_FLAGS.items():
        value = getattr(args, flag.lstrip("-").replace("-", "_"))
        if value is not None:  # already checked and converted by the flag's type
            given[name] = value
    centre, orientation = DEFAULT_CENTRE, None
    if args.task:  # around the task's target, in the target's orientation
        target = task_target(args.task)
        centre, orientation = target.position, target.orientation
        given.setdefault("orientation", orientation)
    path = scenario_file(args.scenario)
    if path is None:  # a kind, or a misspelt one (the error names the kinds)
        return scenario_from_options(args.scenario, given, centre)
    if given.keys() - {"orientation"}:
        raise ScenarioError(f"{', '.join(given)}: options apply to a named kind, not a file")
    return load_scenario(check_files({"--scenario": path})["--scenario"])


def build_camera_source(args: argparse.Namespace):
    import numpy as np

    from shared.sim.scene import scene_objects
    from shared.targets.camera import PinholeCamera
    from shared.targets.camera_tracker import DEFAULT_CAMERA_OFFSET, CameraTracker, pick_ball

    objects = scene_objects(args.task, Path(args.scene) if args.scene else None)
    ball = pick_ball(objects, args.ball)
    target = args.camera_target or ball.position
    position = args.camera_position or tuple(np.add(ball.position, DEFAULT_CAMERA_OFFSET))
    size = {}
    if args.camera_size is not None:
        size = dict(zip(("width", "height"), args.camera_size, strict=True))
    camera = PinholeCamera(
        position=position, target=target, **given(fov_deg=args.camera_fov), **size
    )
    return CameraTracker(
        objects, args.ball, camera, **given(noise_m=args.noise, random_state=args.noise_seed)
    )


def wall_ticks(ctx: ServiceContext, period_s: float) -> Iterator[tuple[float, int]]:
    """(scenario time s, stamp ns) on absolute deadlines of the monotonic clock.

    The stamp is the tick's nominal time (the start's wall clock plus t), the time the
    pose describes. Far behind (a stalled machine), the missed ticks are skipped rather
    than published in a burst, so scenario time keeps up with the wall clock.
    """
    start, start_ns = time.monotonic(), time.time_ns()
    k = 0
    while not ctx.stop.is_set():
        t = k * period_s
        yield t, start_ns + round(t * 1e9)
        k += 1
        delay = start + k * period_s - time.monotonic()
        if delay < -max(5 * period_s, 0.1):
            k = int((time.monotonic() - start) / period_s) + 1
            delay = start + k * period_s - time.monotonic()
        if ctx.stop.wait(max(delay, 0.0)):
            return


def sim_ticks(ctx: ServiceContext, period_s: float) -> Iterator[tuple[float, int]]:
    """(scenario time s, stamp ns) at the simulation clock's ticks, one per period.

    The simulator's ticks sit on its 240 Hz physics steps, up to 2 ms off the period's
    multiples, so a tick counts for the nearest multiple.
    """
    inbox = ctx.bus.inbox(ctx.bus.keys.sim_clock())
    ctx.ready()
    period_ns = round(period_s * 1e9)
    due = 0
    while not ctx.stop.is_set():
        clock = inbox.get(timeout=0.1)
        if clock is None or clock.sim_time_ns < due - period_ns // 2:
            continue
        due = ((2 * clock.sim_time_ns + period_ns) // (2 * period_ns) + 1) * period_ns
        yield clock.sim_time_ns / 1e9, clock.sim_time_ns


def run_tracker(ctx: ServiceContext, args: argparse.Namespace, measure, stats: dict) -> None:
    """Publish what `measure(t)` returns at each tick (None: nothing this tick)."""
    from shared.bus.messages import Pose, Quaternion, TargetPose, Vector3
    from shared.targets.camera_tracker import DelayLine

    publisher = ctx.bus.publisher(ctx.bus.keys.target_pose(args.target))
    delay = DelayLine(round(args.latency * 1e9))
    period = 1.0 / args.rate
    ticks = sim_ticks(ctx, period) if args.clock == "sim" else wall_ticks(ctx, period)
    if args.clock == "wall":
        ctx.ready()
    published = 0
    for t, stamp in ticks:
        value = measure(t)
        if value is not None:
            delay.push(stamp, (stamp, value))
        for captured, (position, orientation) in delay.due(stamp):
            x, y, z = (float(c) for c in position)
            qx, qy, qz, qw = orientation
            publisher.put(
                TargetPose(
                    header=publisher.header("world").model_copy(update={"stamp_ns": captured}),
                    pose=Pose(
                        position=Vector3(x=x, y=y, z=z),
                        orientation=Quaternion(x=qx, y=qy, z=qz, w=qw),
                    ),
                )
            )
            published += 1
        stats["published"] = published
        if args.duration is not None and t >= args.duration:
            return


def scenario_measure(scenario: ScenarioBase) -> Callable[[float], tuple]:
    return lambda t: (scenario.position(t), scenario.orientation)


def camera_measure(
    ctx: ServiceContext, source, args, stats: dict
) -> Callable[[float], tuple | None]:
    from shared.bus.ratelog import RateLimitedLog
    from shared.targets.camera_tracker import BallNotFoundError

    truth = ctx.bus.latest(ctx.bus.keys.object_pose(args.ball))
    ratelog = RateLimitedLog(log, interval_s=5.0)
    stats.update(frames=0, not_found=0)

    def measure(_t: float) -> tuple | None:
        message = truth.value
        position: np.ndarray | tuple = source.ball.position
        if message is not None:
            q = message.pose.position
            position = (q.x, q.y, q.z)
        stats["frames"] += 1
        try:
            return source.measure(position), (0.0, 0.0, 0.0, 1.0)
        except BallNotFoundError as exc:
            stats["not_found"] += 1
            ratelog.warning("lost", "camera: %s", exc)
            return None

    return measure


def run(args: argparse.Namespace) -> int:
    from shared.bus.lifecycle import run_service

    setup_logging(args.log_level)
    # Before the bus opens; a bad scenario or scene is a ValueError: one line, exit 2.
    check_files({"--scene": args.scene}, {"--json": args.json})
    settings = settings_from_args(args)
    source = build_camera_source(args) if args.source == "camera" else None
    scenario = build_scenario(args) if source is None else None
    stats: dict[str, object] = {}

    def body(ctx: ServiceContext) -> None:
        if source is not None:
            measure = camera_measure(ctx, source, args, stats)
        else:
            measure = scenario_measure(scenario)
        run_tracker(ctx, args, measure, stats)

    try:
        code = run_service("tracker", body, settings, ready_at_start=False)
    finally:
        if source is not None:
            source.close()
    if args.json and stats:
        write_json(args.json, stats)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    parser = Parser(
        prog="python -m services.tracker", description="Publish target poses on the bus."
    )
    add_arguments(parser)
    return parse_and_run(parser, run, argv)
