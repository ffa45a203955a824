"""Wiring of the viewer: flags, the Meshcat server process, the feed, the drawing loop.

One thread (this one) talks to Meshcat; bus callbacks or the log player only fill the
`WorldState`, and slow work runs on the painter's worker.
"""

from __future__ import annotations

import argparse
import logging
import threading
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

from shared.cli.boundary import parse_and_run
from shared.cli.bus_options import add_bus_arguments, settings_from_args, setup_logging
from shared.cli.network import check_port_free
from shared.cli.parser import Help, Parser, given
from shared.cli.paths import check_files, check_recording, write_json
from shared.cli.values import dimensions, number

log = logging.getLogger("services.viewer")

RATE_RANGE = (10.0, 30.0)
DEFAULT_RATE_HZ = 20.0
STATS_PERIOD_S = 10.0
SCREENSHOT_SETTLE_S = 1.5  # after the first robot is drawn, let a few frames go out
SCREENSHOT_LATEST_S = 30.0  # with no robot by then, the shot shows the scene as it is


@dataclass
class ViewerStats:
    """Measured over the whole run: what `--json` writes (scripts/viewer_measure.py reads it)."""

    url: str = ""
    frames: int = 0
    seconds: float = 0.0
    rate_hz: float = 0.0
    cpu_share: float = 0.0  # process CPU time / wall time (1.0 = one core)
    first_robot_drawn_s: float | None = None  # since the scene was set up
    first_robot_drawn_unix: float | None = None
    server_cpu_share: float | None = None  # the Meshcat server process's, same measure
    link_updates: int = 0
    meshcat_commands: int = 0
    robots: int = 0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--rate",
        type=number(ge=RATE_RANGE[0], le=RATE_RANGE[1]),
        default=DEFAULT_RATE_HZ,
        help=f"scene updates per second, {RATE_RANGE[0]:g}-{RATE_RANGE[1]:g}",
    )
    parser.add_argument(
        "--host",
        help=Help(
            "interface the web page is served on",
            owner="shared.viewer.meshcat_server:MeshcatServer.start.host",
        ),
    )
    parser.add_argument(
        "--log", metavar="REC.mcap", help="play this recording instead of the live bus"
    )
    parser.add_argument(
        "--model-file",
        help="draw this model's field instead of fetching what the controller reports",
    )
    parser.add_argument(
        "--demos",
        metavar="DEMOS.csv",
        help=Help("demonstrations of the model, in its coordinates", "the model file holds none"),
    )
    parser.add_argument(
        "--trail-seconds",
        type=number(gt=0, le=3600),
        help=Help(
            "how much of the end effector's past to draw, s",
            owner="shared.viewer.world:WorldState.trail_seconds",
        ),
    )
    parser.add_argument(
        "--screenshot",
        metavar="PATH.png",
        help="take one headless-Chromium screenshot once a robot is drawn, then exit",
    )
    parser.add_argument(
        "--screenshot-size",
        type=dimensions(least=64),
        metavar="WIDTHxHEIGHT",
        help=Help("of --screenshot", default_screenshot_size),
    )
    parser.add_argument(
        "--screenshot-delay",
        type=number(ge=0, le=3600),
        default=SCREENSHOT_SETTLE_S,
        help="seconds after the first robot is drawn to take it",
    )
    parser.add_argument("--duration", type=number(gt=0), help="stop after this many seconds")
    parser.add_argument("--json", help="write the run's measurements as JSON")
    add_bus_arguments(parser)


def default_screenshot_size() -> str:
    """`screenshot`'s own size, WIDTHxHEIGHT (imported only when asked)."""
    from shared.cli.parser import owner_default

    return "x".join(map(str, owner_default("shared.viewer.browser:screenshot.size")))


def screenshot_size(args: argparse.Namespace) -> dict[str, tuple[int, int]]:
    """{"size": (WIDTH, HEIGHT)} from --screenshot-size, {} without it."""
    return {} if args.screenshot_size is None else {"size": args.screenshot_size}


def check_inputs(args: argparse.Namespace) -> None:
    """Every file and the web page's address, before the Meshcat server starts:
    UsageError naming the flag."""
    if args.host is not None:  # port 0: any; only whether the address is this machine's
        check_port_free(f"--host {args.host}", args.host, 0)
    check_files(
        {"--model-file": args.model_file, "--demos": args.demos},
        {"--screenshot": args.screenshot, "--json": args.json},
    )
    if args.log is not None:
        check_recording("--log", args.log)


class Viewer:
    """The drawing loop with its Meshcat server; `run(stop)` until stopped."""

    def __init__(self, args: argparse.Namespace, fetcher, demos, source: str) -> None:
        from shared.robots.catalogue import get_robot
        from shared.viewer.meshcat_server import MeshcatServer
        from shared.viewer.painter import Painter
        from shared.viewer.scene import MeshcatScene
        from shared.viewer.world import WorldState

        self.args = args
        self.world = WorldState(**given(trail_seconds=args.trail_seconds))
        self.server = MeshcatServer.start(**given(host=args.host))
        try:
            self.scene = MeshcatScene(self.server.zmq_url)
            self.scene.setup()
            self.painter = Painter(
                self.scene,
                get_robot,
                fetcher,
                default_model=Path(args.model_file).name if args.model_file else None,
                demos=demos,
                source=source,
            )
        except BaseException:
            self.server.stop()  # the scene's socket, if any, goes with the process
            raise
        self.stats = ViewerStats(url=self.server.web_url)

    def close(self) -> None:
        self.painter.close()
        self.scene.close()
        self.server.stop()

    def run(self, stop: threading.Event) -> None:
        from shared.viewer.browser import screenshot

        period = 1.0 / self.args.rate
        t0, cpu0 = time.monotonic(), time.process_time()
        last_stats = t0
        deadline = t0 + self.args.duration if self.args.duration else None
        shot: threading.Thread | None = None
        shot_error: list[str] = []
        next_tick = t0
        while not stop.is_set():
            self.painter.draw(self.world.snapshot())
            now = time.monotonic()
            if now - last_stats >= STATS_PERIOD_S:
                self._log_stats(now - t0, time.process_time() - cpu0)
                last_stats = now
            if deadline is not None and now >= deadline:
                break
            if self.args.screenshot and shot is None and self._settled(now - t0):
                shot = threading.Thread(
                    target=self._screenshot, args=(screenshot, stop, shot_error), daemon=True
                )
                shot.start()
            next_tick += period
            if next_tick < now:  # fell behind: skip, do not burst
                next_tick = now
            stop.wait(max(0.0, next_tick - time.monotonic()))
        self._log_stats(time.monotonic() - t0, time.process_time() - cpu0)
        if shot_error:
            raise RuntimeError(shot_error[0])

    def _settled(self, elapsed: float) -> bool:
        """A robot was drawn `--screenshot-delay` ago, or none came in SCREENSHOT_LATEST_S."""
        drawn = self.painter.counts.first_robot_drawn_s
        if drawn is None and elapsed >= SCREENSHOT_LATEST_S:
            log.warning("no robot after %.0f s: taking the screenshot anyway", elapsed)
            return True
        return drawn is not None and elapsed >= drawn + self.args.screenshot_delay

    def _screenshot(self, take, stop: threading.Event, errors: list[str]) -> None:
        try:
            path = take(self.server.web_url, self.args.screenshot, **screenshot_size(self.args))
            log.info("screenshot written to %s", path)
        except Exception as exc:
            errors.append(f"screenshot failed: {exc}")
        stop.set()

    def _log_stats(self, seconds: float, cpu: float) -> None:
        counts = self.painter.counts
        self.stats.frames = counts.frames
        self.stats.seconds = round(seconds, 3)
        self.stats.rate_hz = round(counts.frames / seconds, 2) if seconds > 0 else 0.0
        self.stats.cpu_share = round(cpu / seconds, 4) if seconds > 0 else 0.0
        self.stats.first_robot_drawn_s = counts.first_robot_drawn_s
        self.stats.first_robot_drawn_unix = counts.first_robot_drawn_unix
        server_cpu = self.server.cpu_seconds()
        if server_cpu is not None and seconds > 0:
            self.stats.server_cpu_share = round(server_cpu / seconds, 4)
        self.stats.link_updates = counts.link_updates
        self.stats.meshcat_commands = self.scene.commands
        self.stats.robots = sum(1 for _ in self.world.snapshot().robots)
        log.info(
            "%d frames in %.1f s (%.1f Hz), CPU %.0f %% of a core, %d robots",
            self.stats.frames,
            seconds,
            self.stats.rate_hz,
            100 * self.stats.cpu_share,
            self.stats.robots,
        )


def _announce(url: str) -> None:
    log.info("viewer at %s", url)
    # The URL is the command's output (DESIGN: `attractor viewer` prints its URL).
    print(url, flush=True)


def run(args: argparse.Namespace) -> int:
    setup_logging(args.log_level)
    check_inputs(args)
    settings = settings_from_args(args)
    from shared.bus.lifecycle import ServiceContext, install_stop_handlers, run_service
    from shared.viewer.meshcat_server import MeshcatServerError
    from shared.viewer.model_source import bus_fetcher, file_fetcher, read_inputs

    # A model file or demonstrations that do not read: ValueError, one line, exit 2.
    demos = read_inputs(args.model_file, args.demos)
    result: dict[str, object] = {}

    def serve(viewer: Viewer, stop: threading.Event) -> None:
        _announce(viewer.server.web_url)
        try:
            viewer.run(stop)
        finally:
            result.update(asdict(viewer.stats))
            viewer.close()

    if args.log:
        from shared.bus.keys import Keys
        from shared.viewer.feeds import play_log

        stop = install_stop_handlers()
        fetcher = file_fetcher(args.model_file) if args.model_file else None
        try:
            viewer = Viewer(args, fetcher, demos, source=f"log {Path(args.log).name}")
        except MeshcatServerError as exc:
            log.error("%s", exc)
            return 1
        player = threading.Thread(
            target=play_log,
            args=(args.log, viewer.world, stop),
            kwargs={"keys": Keys(settings.prefix)},
            name="log-player",
            daemon=True,
        )
        player.start()
        try:
            serve(viewer, stop)
        except Exception as exc:
            log.error("viewer failed: %s", exc)
            return 1
        code = 0
    else:

        def body(ctx: ServiceContext) -> None:
            from shared.viewer.feeds import subscribe_world

            fetcher = file_fetcher(args.model_file) if args.model_file else bus_fetcher(ctx.bus)
            try:
                viewer = Viewer(args, fetcher, demos, source="live bus")
            except MeshcatServerError as exc:
                log.error("%s", exc)
                result["error"] = str(exc)
                return
            subscribers = subscribe_world(ctx.bus, viewer.world)
            ctx.ready()
            try:
                serve(viewer, ctx.stop)
            finally:
                for subscriber in subscribers:
                    subscriber.undeclare()

        code = run_service("viewer", body, settings, ready_at_start=False)
        code = 1 if "error" in result else code
    if args.json and result:
        write_json(args.json, result)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    parser = Parser(
        prog="python -m services.viewer",
        description="The live scene in Meshcat: robots, targets, trails, the learned field.",
    )
    add_arguments(parser)
    return parse_and_run(parser, run, argv)
