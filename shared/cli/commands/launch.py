"""`attractor up`: the whole stack in one terminal (logic in shared/launch)."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_stack_arguments(parser: argparse.ArgumentParser, *, scenario: str | None) -> None:
    """The stack's choices, shared by `up` and `demo`; each also `ATTRACTOR_<FLAG>`."""
    from shared.bus.options import add_bus_arguments, add_env_argument
    from shared.cli.parser import Switch

    add_env_argument(
        parser,
        "--robot",
        default="katana",
        help="robot to simulate and control (ATTRACTOR_ROBOT; katana)",
    )
    add_env_argument(parser, "--task", help="task (ATTRACTOR_TASK)")
    if scenario is not None:  # the demo's tracker has its own
        add_env_argument(
            parser,
            "--scenario",
            default=scenario,
            help=f"tracker scenario (ATTRACTOR_SCENARIO; {scenario})",
        )
    add_env_argument(
        parser, "--target", default="target", help="target name (ATTRACTOR_TARGET; target)"
    )
    add_env_argument(
        parser,
        "--record",
        type=Path,
        metavar="PATH",
        help="MCAP file the recorder writes (ATTRACTOR_RECORD; default recordings/...)",
    )
    parser.add_argument(
        "--lockstep",
        action=Switch,
        help="simulator and controller in lock-step (ATTRACTOR_LOCKSTEP)",
    )
    add_env_argument(
        parser,
        "--trainer-host",
        default="127.0.0.1",
        help="trainer's HTTP host (ATTRACTOR_TRAINER_HOST; 127.0.0.1)",
    )
    add_env_argument(
        parser,
        "--trainer-port",
        type=int,
        default="8000",
        help="trainer's HTTP port (ATTRACTOR_TRAINER_PORT; 8000)",
    )
    add_env_argument(
        parser,
        "--data-dir",
        type=Path,
        default="data/trainer",
        help="trainer's data directory (ATTRACTOR_DATA_DIR; data/trainer)",
    )
    add_env_argument(
        parser,
        "--grace",
        type=float,
        default="5.0",
        help="seconds between SIGTERM and SIGKILL when stopping (ATTRACTOR_GRACE; 5)",
    )
    add_bus_arguments(parser)


def stack_options(args: argparse.Namespace, **overrides: object):  # -> StackOptions
    from shared.bus.options import settings_from_args
    from shared.launch.services import StackOptions
    from shared.launch.stack import hub_endpoint

    values = dict(
        robot=args.robot,
        task=args.task,
        scenario=getattr(args, "scenario", "shifts"),
        target=args.target,
        record=args.record,
        hub=hub_endpoint(settings_from_args(args)),
        trainer_host=args.trainer_host,
        trainer_port=args.trainer_port,
        data_dir=args.data_dir,
        lockstep=args.lockstep,
    )
    values.update(overrides)
    return StackOptions(**values)


def _up_handler(args: argparse.Namespace) -> int:
    from shared.bus.options import settings_from_args, setup_logging
    from shared.cli.commands import command_names
    from shared.launch.up import run_up

    setup_logging(args.log_level)
    options = stack_options(args, viewer=not args.no_viewer)  # ValueError: exit 2, one line
    without = {name.strip() for name in args.without.split(",") if name.strip()}
    return run_up(options, settings_from_args(args), command_names() - without, grace_s=args.grace)


def _demo_handler(args: argparse.Namespace) -> int:
    import logging
    import time

    from shared.bus.options import settings_from_args, setup_logging
    from shared.cli.commands import command_names
    from shared.cli.paths import write_json
    from shared.launch.demo import DemoError, DemoOptions, format_summary, run_demo

    setup_logging(args.log_level)
    logging.getLogger("httpx").setLevel(logging.WARNING)  # one line per job poll otherwise
    record = args.record or Path(time.strftime(f"recordings/demo-{args.robot}-%Y%m%d-%H%M%S.mcap"))
    record.parent.mkdir(parents=True, exist_ok=True)
    stack = stack_options(args, viewer=not args.headless, record=record)  # ValueError: exit 2
    shift = tuple(float(v) for v in args.shift.split(",")) if args.shift else None
    if shift is not None and len(shift) != 3:
        raise ValueError(f"--shift needs DX,DY,DZ, got {args.shift!r}")
    options = DemoOptions(stack, shift=shift, shift_after_s=args.shift_after, grace_s=args.grace)
    try:
        summary = run_demo(options, settings_from_args(args), command_names())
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
    from shared.bus.options import settings_from_args, setup_logging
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
    from shared.bus.options import add_bus_arguments, add_env_argument

    alive = subparsers.add_parser(
        "alive", help="list live services (liveliness tokens); exit 1 if a named one is not"
    )
    alive.add_argument("services", nargs="*", metavar="SERVICE", help="services that must be alive")
    alive.add_argument(
        "--here", action="store_true", help="only instances on this host (a health check)"
    )
    add_env_argument(
        alive,
        "--timeout",
        type=float,
        default="2.0",
        help="seconds to collect tokens (ATTRACTOR_TIMEOUT; 2)",
    )
    add_bus_arguments(alive)
    alive.set_defaults(handler=_alive_handler)

    up = subparsers.add_parser(
        "up", help="run the whole stack (hub, trainer, simulator, ...) until Ctrl-C"
    )
    add_stack_arguments(up, scenario="shifts")
    up.add_argument("--no-viewer", action="store_true", help="do not start the viewer")
    add_env_argument(
        up,
        "--without",
        default="",
        metavar="SERVICE,...",
        help="services not to start, e.g. controller,tracker to leave the arm to "
        "`attractor demo` (ATTRACTOR_WITHOUT)",
    )
    up.set_defaults(handler=_up_handler)

    demo = subparsers.add_parser(
        "demo",
        help="end to end: teach in simulation, train, alias production, reach a shifted target "
        "(the learning core's demo on the bundled examples is `attractor examples`)",
    )
    add_stack_arguments(demo, scenario=None)
    demo.add_argument("--headless", action="store_true", help="no viewer")
    add_env_argument(
        demo,
        "--shift",
        metavar="DX,DY,DZ",
        help="how the target moves once the motion has started, m (ATTRACTOR_SHIFT; default "
        "3 cm away from the side the demonstrations come from)",
    )
    add_env_argument(
        demo,
        "--shift-after",
        type=float,
        default="1.0",
        help="seconds after the target appears that it moves (ATTRACTOR_SHIFT_AFTER; 1)",
    )
    demo.add_argument("--json", metavar="SUMMARY", help="write the summary as JSON")
    demo.set_defaults(handler=_demo_handler)
