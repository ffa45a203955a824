"""`attractor up`: the whole stack in one terminal (logic in shared/launch)."""

from __future__ import annotations

import argparse
from pathlib import Path

from shared.cli.names import ALIVE_SERVICE, ROBOT, STACK_SERVICES, TASK
from shared.cli.parser import Help, given
from shared.cli.values import PORT, bus_name, number, vector_of
from shared.launch.restart import RESTART_POLICIES

ALIVE_TIMEOUT_S = 2.0  # `attractor alive`'s wait for liveliness tokens
STACK = "shared.launch.services:StackOptions"  # the owner of the stack flags' defaults
DEMO = "shared.launch.demo:DemoOptions"
SECONDS = number(ge=0, le=600)


def add_stack_arguments(
    parser: argparse.ArgumentParser, *, scenario: bool, grace_owner: str
) -> None:
    """The stack's choices, shared by `up` and `demo`: None when not given, StackOptions'
    defaults then (`scenario`: the command has --scenario; the demo's tracker has its own)."""
    from shared.cli.bus_options import add_bus_arguments

    parser.add_argument(
        "--robot", type=ROBOT, help=Help("robot to simulate and control", owner=f"{STACK}.robot")
    )
    parser.add_argument("--task", type=TASK, help=Help("task", "the robot's task"))
    if scenario:
        parser.add_argument(
            "--scenario",
            help=Help("tracker scenario: a kind or a file", owner=f"{STACK}.scenario"),
        )
    parser.add_argument(
        "--target", type=bus_name, help=Help("target name", owner=f"{STACK}.target")
    )
    parser.add_argument(
        "--record",
        type=Path,
        metavar="PATH",
        help=Help("MCAP file the recorder writes", "recordings/..."),
    )
    parser.add_argument(
        "--lockstep", action="store_true", help="simulator and controller in lock-step"
    )
    parser.add_argument(
        "--trainer-host", help=Help("trainer's HTTP host", owner=f"{STACK}.trainer_host")
    )
    parser.add_argument(
        "--trainer-port",
        type=PORT,
        help=Help("trainer's HTTP port", owner=f"{STACK}.trainer_port"),
    )
    parser.add_argument(
        "--data-dir",
        type=Path,
        help=Help("trainer's data directory", owner=f"{STACK}.data_dir"),
    )
    parser.add_argument(
        "--grace",
        type=SECONDS,
        help=Help("seconds between SIGTERM and SIGKILL when stopping", owner=grace_owner),
    )
    add_bus_arguments(parser)


def stack_options(args: argparse.Namespace, settings, **overrides: object):  # -> StackOptions
    """The flags given, StackOptions' defaults for the others; `overrides` win."""
    from shared.launch.services import StackOptions
    from shared.launch.stack import hub_endpoint

    values = given(
        robot=args.robot,
        task=args.task,
        scenario=getattr(args, "scenario", None),
        target=args.target,
        record=args.record,
        trainer_host=args.trainer_host,
        trainer_port=args.trainer_port,
        data_dir=args.data_dir,
    )
    values.update(hub=hub_endpoint(settings), lockstep=args.lockstep)
    values.update(overrides)
    return StackOptions(**values)


def _up_handler(args: argparse.Namespace) -> int:
    from shared.cli.bus_options import settings_from_args, setup_logging
    from shared.cli.commands import command_names
    from shared.launch.checks import check_scenario, check_stack
    from shared.launch.services import stack_services
    from shared.launch.up import run_up

    setup_logging(args.log_level)
    settings = settings_from_args(args)
    options = stack_options(args, settings, viewer=not args.no_viewer)  # ValueError: exit 2
    if args.scenario is not None:
        check_scenario("--scenario", args.scenario)
    commands = command_names() - set(args.without or [])
    # Everything a service would refuse, before the first one starts.
    check_stack(options, [s for s in stack_services(options) if s.command in commands])
    return run_up(options, settings, commands, restart=args.restart, **given(grace_s=args.grace))


def default_recording(robot: str) -> Path:
    """Where `attractor demo` records without --record: named for the robot the stack
    runs (StackOptions' default when --robot is not given) and the time."""
    import time

    return Path(time.strftime(f"recordings/demo-{robot}-%Y%m%d-%H%M%S.mcap"))


def _demo_handler(args: argparse.Namespace) -> int:
    import dataclasses
    import logging

    from shared.cli.bus_options import settings_from_args, setup_logging
    from shared.cli.commands import command_names
    from shared.cli.paths import check_files, write_json
    from shared.launch.demo import DemoError, DemoOptions, check_demo, format_summary, run_demo

    setup_logging(args.log_level)
    logging.getLogger("httpx").setLevel(logging.WARNING)  # one line per job poll otherwise
    check_files(outputs={"--json": args.json})
    settings = settings_from_args(args)
    stack = stack_options(args, settings, viewer=not args.headless)  # ValueError: exit 2
    stack = dataclasses.replace(stack, record=args.record or default_recording(stack.robot))
    timing = given(shift_after_s=args.shift_after, grace_s=args.grace)
    options = DemoOptions(stack, shift=args.shift, **timing)
    check_demo(options)  # everything, before the first service starts
    try:
        summary = run_demo(options, settings, command_names())
    except DemoError as exc:
        logging.getLogger("launch.demo").error("demo failed: %s", exc)
        return 1
    print("\n" + format_summary(summary), flush=True)
    if args.json:
        write_json(args.json, summary.model_dump())
    return 0 if summary.reached else 1


def _alive_handler(args: argparse.Namespace) -> int:
    import socket

    from shared.bus.lifecycle import alive_services
    from shared.cli.bus_options import settings_from_args, setup_logging
    from shared.launch.stack import open_launcher_bus

    setup_logging(args.log_level)
    with open_launcher_bus(settings_from_args(args)) as bus:
        found = alive_services(bus, timeout_s=args.timeout)
    if args.here:  # instances are named HOST-PID: keep this host's (this container's)
        host = socket.gethostname() + "-"
        found = {s: [i for i in ins if i.startswith(host)] for s, ins in found.items()}
        found = {s: ins for s, ins in found.items() if ins}
    for service in sorted(found):
        print(f"{service}: {', '.join(sorted(found[service]))}")
    missing = sorted(set(args.services) - set(found))
    if missing:
        print(f"not alive: {', '.join(missing)}")
        return 1
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    from shared.cli.bus_options import add_bus_arguments

    alive = subparsers.add_parser(
        "alive", help="list live services (liveliness tokens); exit 1 if a named one is not"
    )
    alive.add_argument(
        "services",
        nargs="*",
        type=ALIVE_SERVICE,
        metavar="SERVICE",
        help="services that must be alive",
    )
    alive.add_argument(
        "--here", action="store_true", help="only instances on this host (a health check)"
    )
    alive.add_argument(
        "--timeout",
        type=number(gt=0, le=600),
        default=ALIVE_TIMEOUT_S,
        help="seconds to collect tokens",
    )
    add_bus_arguments(alive)
    alive.set_defaults(handler=_alive_handler)

    up = subparsers.add_parser(
        "up", help="run the whole stack (hub, trainer, simulator, ...) until Ctrl-C"
    )
    add_stack_arguments(up, scenario=True, grace_owner="shared.launch.up:run_up.grace_s")
    up.add_argument("--no-viewer", action="store_true", help="do not start the viewer")
    up.add_argument(
        "--without",
        type=STACK_SERVICES,
        metavar="SERVICE,...",
        help="services not to start, e.g. controller,tracker to leave the arm to `attractor demo`",
    )
    up.add_argument(
        "--restart",
        choices=RESTART_POLICIES,
        default="no",
        help="start a service that dies again: no, or on-failure (a non-zero exit or a "
        "signal; after 1 s, doubling to 30 s for one that keeps dying, back to 1 s after 60 s up)",
    )
    up.set_defaults(handler=_up_handler)

    demo = subparsers.add_parser(
        "demo",
        help="end to end: teach in simulation, train, alias production, reach a shifted target "
        "(the learning core's demo on the bundled examples is `attractor examples`)",
    )
    add_stack_arguments(demo, scenario=False, grace_owner=f"{DEMO}.grace_s")
    demo.add_argument("--headless", action="store_true", help="no viewer")
    demo.add_argument(
        "--shift",
        type=vector_of(3, "DX,DY,DZ"),
        metavar="DX,DY,DZ",
        help=Help("how the target moves once the motion has started, m", _default_shift),
    )
    demo.add_argument(
        "--shift-after",
        type=SECONDS,
        help=Help("seconds after the target appears that it moves", owner=f"{DEMO}.shift_after_s"),
    )
    demo.add_argument("--json", metavar="SUMMARY", help="write the summary as JSON")
    demo.set_defaults(handler=_demo_handler)


def _default_shift() -> str:
    from shared.cli.parser import owner_default

    centimetres = 100 * owner_default(f"{DEMO}.shift_m")
    return f"{centimetres:g} cm away from the side the demonstrations come from"
