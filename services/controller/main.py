"""Wiring of the controller: flags, start-up checks, and the loop in `loop.py`.

`--robot` may be repeated; `--model`, `--model-file` and `--target` given after a
`--robot` belong to that robot, given before any `--robot` they are every robot's default.
`--robot KIND:NAME` serves a catalogue robot under a name of its own on the bus (several
robots of one kind in one process).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
from collections.abc import Sequence
from pathlib import Path

from shared.bus.defaults import DEFAULT_TARGET
from shared.cli.boundary import parse_and_run
from shared.cli.bus_options import add_bus_arguments, settings_from_args, setup_logging
from shared.cli.parser import Help, Parser, given
from shared.cli.paths import check_files, write_json
from shared.cli.values import bus_name, number
from shared.sim.defaults import DEFAULT_SPACING

log = logging.getLogger("services.controller")

PER_ROBOT = ("model", "model_file", "target")
RATE = number(gt=0, le=1000)  # Hz
# The owner of the control law flags' defaults (--rate, --speed-factor, ...).
OPTIONS = "shared.control.controller:ControllerOptions"


class PerRobot(argparse.Action):
    """`--robot` opens an entry; `--model`, `--model-file`, `--target` fill the last one."""

    def __call__(self, parser, namespace, value, option_string=None) -> None:
        entries = list(getattr(namespace, "robots", None) or [])
        if self.dest == "robot":
            entries.append({"robot": value})
        elif entries:
            if self.dest in entries[-1]:
                parser.error(f"{option_string} given twice for robot {entries[-1]['robot']}")
            entries[-1][self.dest] = value
        else:
            setattr(namespace, self.dest, value)
        namespace.robots = entries


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.set_defaults(robots=None)
    parser.add_argument(
        "--robot",
        action=PerRobot,
        help="robot to control, repeatable; KIND:NAME for a catalogue robot under a bus name "
        "of its own (the variable: comma-separated)",
    )
    parser.add_argument("--model-file", action=PerRobot, help="model JSON to drive with")
    parser.add_argument(
        "--model",
        action=PerRobot,
        help="NAME@ALIAS or NAME@VERSION from the trainer, over the bus; follows the alias "
        "(or @latest) as it moves",
    )
    parser.add_argument(
        "--target",
        action=PerRobot,
        type=bus_name,
        default=DEFAULT_TARGET,
        help="target whose pose to reach, targets/NAME/pose",
    )
    parser.add_argument(
        "--policy",
        choices=["ds", "dmp"],
        default="ds",
        help="what the model files hold: ds, a learned stable DS (attractor fit, the "
        "trainer); dmp, the DMP baseline (attractor dmp-fit), read from --model-file only",
    )
    parser.add_argument("--rate", type=RATE, help=Help("loop rate, Hz", owner=f"{OPTIONS}.rate_hz"))
    parser.add_argument(
        "--lockstep",
        action="store_true",
        help="answer each joint state at once (the simulator's lock-step mode)",
    )
    parser.add_argument(
        "--timer",
        choices=["deadline", "sleep"],
        default="deadline",
        help="absolute deadlines t0 + k / rate, or a plain time.sleep(1 / rate) after each "
        "tick (the baseline a user would write; it drifts)",
    )
    parser.add_argument(
        "--batch",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="robots sharing a model share one GMR evaluation per tick; --no-batch steps "
        "them one by one",
    )
    parser.add_argument(
        "--wait-for-model",
        action="store_true",
        help="with --model NAME@ALIAS: if the alias is not set yet, hold and load the model "
        "when its ModelEvent comes, instead of exiting 2 (a fresh stack: attractor up)",
    )
    parser.add_argument(
        "--outside",
        choices=["stop", "fallback"],
        default="fallback",
        help="out of region C or below the confidence threshold: hold, or drive with the "
        "attractor's globally stable linear system",
    )
    parser.add_argument(
        "--speed-factor",
        type=number(ge=0, le=100),
        help=Help("scales the model's velocity", owner=f"{OPTIONS}.speed_factor"),
    )
    parser.add_argument(
        "--max-speed",
        type=number(gt=0, le=100),
        help=Help("Cartesian speed clamp, m/s", owner=f"{OPTIONS}.max_speed"),
    )
    parser.add_argument(
        "--tolerance",
        type=number(gt=0, le=10),
        help=Help(
            "converged within this distance of the target, m; moves again beyond twice it",
            owner=f"{OPTIONS}.tolerance",
        ),
    )
    parser.add_argument(
        "--velocity-scale",
        type=number(gt=0, le=100),
        help=Help(
            "factor on the joint velocity limits (below 1: a slowed robot)",
            owner=f"{OPTIONS}.velocity_scale",
        ),
    )
    parser.add_argument(
        "--confidence-threshold",
        type=number(),  # a log density: negative as often as not (the paper's -10)
        help=Help("confidence map threshold (Eq. 18)", "the model's own"),
    )
    parser.add_argument(
        "--spacing",
        type=number(ge=-100, le=100),
        default=DEFAULT_SPACING,
        help="robot i sits i * SPACING m along y from its catalogue base, as in the simulator",
    )
    parser.add_argument("--status-rate", type=RATE, default=4.0, help="status messages per second")
    parser.add_argument(
        "--fetch-timeout",
        type=number(gt=0, le=3600),
        default=3.0,
        help="wait this long for the trainer's answer to a model query, s",
    )
    parser.add_argument("--duration", type=number(gt=0), help="stop after, s")
    parser.add_argument("--json", help="write the final status as JSON on exit")
    add_bus_arguments(parser)


class StartupError(ValueError):
    """Bad input found before the loop starts: one line, exit code 2."""


def robot_entries(args: argparse.Namespace) -> list[dict[str, str]]:
    # ATTRACTOR_ROBOT=a,b is --robot's default (the parser's): --robot a --robot b.
    entries = args.robots or [
        {"robot": n.strip()} for n in (args.robot or "").split(",") if n.strip()
    ]
    if not entries:
        raise StartupError("give --robot NAME")
    resolved = []
    for entry in entries:
        full = {key: entry.get(key, getattr(args, key)) for key in PER_ROBOT}
        if "model" in entry or "model_file" in entry:  # its own model replaces the default
            full["model"], full["model_file"] = entry.get("model"), entry.get("model_file")
        full["robot"] = entry["robot"]
        resolved.append(full)
    names = [robot_kind_and_name(e["robot"])[1] for e in resolved]
    if len(set(names)) != len(names):
        raise StartupError(f"a robot is named twice: {', '.join(names)}")
    return resolved


def robot_kind_and_name(text: str) -> tuple[str, str]:
    """`KIND` or `KIND:NAME` -> (catalogue robot, its name on the bus)."""
    kind, sep, name = text.partition(":")
    if not kind or (sep and not name) or any(c in name for c in "/*$?# "):
        raise StartupError(
            f"--robot {text!r}: expected KIND or KIND:NAME (NAME without / * $ ? # or spaces)"
        )
    return kind, name or kind


def controller_options(args: argparse.Namespace):  # -> ControllerOptions
    """The control law's options: the flags given, ControllerOptions' defaults for the rest."""
    from shared.control import ControllerOptions

    options = given(
        period_s=None if args.rate is None else 1.0 / args.rate,
        speed_factor=args.speed_factor,
        max_speed=args.max_speed,
        tolerance=args.tolerance,
        resume_distance=None if args.tolerance is None else 2 * args.tolerance,
        velocity_scale=args.velocity_scale,
    )
    try:
        return ControllerOptions(**options)
    except ValueError as exc:
        raise StartupError(str(exc)) from None


def rate_hz(args: argparse.Namespace) -> float:
    """--rate, or the rate of ControllerOptions' period."""
    from shared.control import ControllerOptions

    return args.rate if args.rate is not None else ControllerOptions().rate_hz


def build(args: argparse.Namespace):
    """Controllers, model sources and the file models, or StartupError."""
    from services.controller.loop import RobotSlot
    from services.controller.models import (
        ModelSource,
        ModelSpecError,
        PolicySettings,
        load_file_policy,
    )
    from shared.control import Controller, UnsuitableModelError
    from shared.control.dmp_policy import load_dmp_policy
    from shared.ds import ModelFileError
    from shared.robots import Kinematics, get_robot
    from shared.robots.catalogue import UnknownRobotError
    from shared.robots.urdf_limits import URDFError

    options = controller_options(args)
    rate = rate_hz(args)
    settings = PolicySettings(args.outside, args.confidence_threshold)
    slots, sources, file_policies = [], [], {}
    loaded: dict[Path, object] = {}  # one policy per file: robots sharing it are batched
    for i, entry in enumerate(robot_entries(args)):
        kind, name = robot_kind_and_name(entry["robot"])
        try:
            spec = get_robot(kind)
        except (UnknownRobotError, URDFError) as exc:
            raise StartupError(str(exc)) from None
        base = spec.base_position
        spec = dataclasses.replace(
            spec, name=name, base_position=(base[0], base[1] + i * args.spacing, base[2])
        )
        if bool(entry["model"]) == bool(entry["model_file"]):
            raise StartupError(
                f"robot {spec.name}: give one of --model-file PATH or --model NAME@ALIAS"
            )
        if args.policy == "dmp" and not entry["model_file"]:
            raise StartupError(
                f"robot {spec.name}: --policy dmp reads a DMP file: give --model-file DMP.json "
                "(the trainer serves learned models only)"
            )
        try:
            if args.policy == "dmp":
                source = ModelSource(file=Path(entry["model_file"]))
                file_policies[i] = load_dmp_policy(source.file, 1.0 / rate, args.outside)
            elif entry["model_file"]:
                source = ModelSource(file=Path(entry["model_file"]))
                key = source.file.resolve()
                if key not in loaded:
                    loaded[key] = load_file_policy(source.file, settings)
                file_policies[i] = loaded[key]
            else:
                source = ModelSource.parse(entry["model"])
        except (ModelFileError, UnsuitableModelError, ModelSpecError) as exc:
            raise StartupError(str(exc)) from None
        slots.append(RobotSlot(Controller(spec, options, Kinematics(spec)), entry["target"]))
        sources.append(source)
    return slots, sources, file_policies, settings


def check_files_of(args: argparse.Namespace) -> None:
    """Each --model-file readable, --json writable and not one of them (UsageError)."""
    files = {entry.get("model_file") for entry in args.robots or []} | {args.model_file}
    for path in sorted(f for f in files if f) or [None]:
        check_files({"--model-file": path}, {"--json": args.json})


def run(args: argparse.Namespace) -> int:
    setup_logging(args.log_level)
    check_files_of(args)  # and the bus settings, before anything loads
    bus_settings = settings_from_args(args)
    try:
        slots, sources, file_policies, settings = build(args)
    except StartupError as exc:
        log.error("%s", exc)
        return 2
    from services.controller.loop import Runner
    from services.controller.models import LOAD_ERRORS, ModelLoader, load_bus_policy
    from shared.bus.lifecycle import ServiceContext, run_service
    from shared.distribution import ModelNotFoundError

    outcome: dict[str, object] = {"code": 0}

    def body(ctx: ServiceContext) -> None:
        for i, policy in file_policies.items():
            slots[i].controller.set_policy(policy)
        fetched = {}  # one policy per model source: robots sharing it are batched
        for i, source in enumerate(sources):
            if source.file is not None:
                continue
            try:
                if source not in fetched:
                    fetched[source] = load_bus_policy(
                        ctx.bus, source, source.ref, settings, args.fetch_timeout
                    )
                policy = fetched[source]
            except ModelNotFoundError as exc:
                if not args.wait_for_model or source.ref.isdigit():
                    log.error("%s", exc)
                    outcome["code"] = 2
                    return
                # An alias not set yet (a fresh stack): the ModelEvent that sets it loads it.
                log.warning("%s; waiting for %s to be published", exc, source.label)
                continue
            except LOAD_ERRORS as exc:
                log.error("%s", exc)
                outcome["code"] = 2
                return
            slots[i].controller.set_policy(policy)
        for slot in slots:
            log.info(
                "robot %s: model %s, target %s, %s at %g Hz, outside C: %s, batching %s",
                slot.name,
                slot.controller.model_label,
                slot.target,
                "lock-step" if args.lockstep else f"{args.timer} timer",
                rate_hz(args),
                args.outside,
                "on" if args.batch else "off",
            )
        bus_sources = any(s.file is None for s in sources)
        loader = (
            ModelLoader(ctx.bus, sources, settings, args.fetch_timeout) if bus_sources else None
        )
        runner = Runner(
            ctx,
            slots,
            rate_hz=rate_hz(args),
            lockstep=args.lockstep,
            status_rate_hz=args.status_rate,
            loader=loader,
            duration_s=args.duration,
            timer=args.timer,
            batch=args.batch,
        )
        runner.run()
        outcome["status"] = runner.final_status

    code = run_service("controller", body, bus_settings, ready_at_start=False)
    if args.json and "status" in outcome:
        write_json(args.json, outcome["status"])
    return code or int(outcome["code"])


def main(argv: Sequence[str] | None = None) -> int:
    parser = Parser(
        prog="python -m services.controller",
        description="Drive robots to their targets with learned stable dynamical systems.",
    )
    add_arguments(parser)
    return parse_and_run(parser, run, argv)
