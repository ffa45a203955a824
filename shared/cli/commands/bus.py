"""`attractor bus | record | recorder | replay | inspect`: the hub, recording, replay.

Heavy imports (Zenoh, MCAP) happen inside the handlers so that `attractor --help` is fast.
"""

from __future__ import annotations

import argparse

from shared.cli.parser import Help, given
from shared.cli.paths import UsageError, check_files, check_recording, write_json
from shared.cli.values import number

REPLAY = "shared.bus.replay:replay"  # the owner of --rate's and --settle's defaults


def _bus_handler(args: argparse.Namespace) -> int:
    from shared.bus.lifecycle import ServiceContext, run_service
    from shared.cli.bus_options import settings_from_args, setup_logging
    from shared.cli.network import check_endpoints_free

    setup_logging(args.log_level)
    settings = settings_from_args(args)
    # The hub listens where everyone else connects, unless told otherwise.
    listen = args.listen or next((e for e in settings.connect if e.startswith("tcp/")), None)
    if listen is None:
        raise UsageError("attractor bus: give --listen ENDPOINT (no tcp/ endpoint to listen on)")
    # The hub must own its endpoint: a taken port is named now, not by Zenoh's words.
    check_endpoints_free("--listen" if args.listen else "--zenoh-connect", [listen])

    def body(ctx: ServiceContext) -> None:
        ctx.stop.wait()

    return run_service("bus", body, settings, hub=listen)


def _replay_handler(args: argparse.Namespace) -> int:
    from dataclasses import asdict

    from shared.bus.lifecycle import ServiceContext, run_service
    from shared.bus.replay import replay
    from shared.cli.bus_options import settings_from_args, setup_logging

    setup_logging(args.log_level)
    check_files({"LOG.mcap": args.log}, {"--json": args.json})
    check_recording("LOG.mcap", args.log)
    settings = settings_from_args(args)
    topics = [key for item in args.topics or [] for key in item]  # each item: a list of keys
    result: dict[str, object] = {}

    def body(ctx: ServiceContext) -> None:
        options = given(rate=args.rate, settle_s=args.settle)
        if args.max:
            options["rate"] = None  # as fast as possible
        report = replay(ctx.bus, args.log, ctx.stop, topics=topics or None, **options)
        result.update(asdict(report))

    code = run_service("replay", body, settings)
    if args.json and result:
        write_json(args.json, result)
    return code


def _inspect_handler(args: argparse.Namespace) -> int:
    from shared.bus.inspection import format_summary, inspect_recording

    check_files({"REC.mcap": args.recording}, {"--json": args.json})
    check_recording("REC.mcap", args.recording)
    summary = inspect_recording(args.recording)
    print(format_summary(summary))
    if args.json:
        write_json(args.json, summary.model_dump(mode="json"))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    from services.recorder.main import add_arguments as add_recorder_arguments
    from services.recorder.main import run as recorder_run
    from shared.cli.bus_options import add_bus_arguments, key_expressions
    from shared.cli.network import hub_endpoint

    bus = subparsers.add_parser(
        "bus", help="run the bus hub (tcp/127.0.0.1:7447) that other processes connect to"
    )
    bus.add_argument(
        "--listen",
        type=hub_endpoint,
        metavar="ENDPOINT",
        help=Help("hub endpoint, tcp/HOST:PORT", "the first of --zenoh-connect"),
    )
    add_bus_arguments(bus)
    bus.set_defaults(handler=_bus_handler)

    rec = subparsers.add_parser("record", help="record the bus into an MCAP log until Ctrl-C")
    add_recorder_arguments(rec, out_required=True)
    rec.set_defaults(handler=recorder_run)

    service = subparsers.add_parser("recorder", help="the recorder service")
    add_recorder_arguments(service, out_required=False)
    service.set_defaults(handler=recorder_run)

    rep = subparsers.add_parser("replay", help="replay an MCAP log on the bus")
    rep.add_argument("log", metavar="LOG.mcap", help="recording to replay")
    speed = rep.add_mutually_exclusive_group()
    speed.add_argument(
        "--rate",
        type=number(gt=0, le=1e6),
        help=Help("speed factor on the recorded timing", owner=f"{REPLAY}.rate"),
    )
    speed.add_argument("--max", action="store_true", help="as fast as possible, in order")
    rep.add_argument(
        "--topics",
        nargs="+",
        type=key_expressions,
        metavar="KEYEXPR",
        help="replay only keys matching these key expressions (the variable: comma-separated)",
    )
    rep.add_argument(
        "--settle",
        type=number(ge=0, le=3600),
        help=Help(
            "wait up to this long for subscribers before starting, s", owner=f"{REPLAY}.settle_s"
        ),
    )
    rep.add_argument("--json", help="write the replay's counts as JSON")
    add_bus_arguments(rep)
    rep.set_defaults(handler=_replay_handler)

    ins = subparsers.add_parser(
        "inspect",
        help="summarise a recording: topics, models in control, states, loop health, reaches",
    )
    ins.add_argument("recording", metavar="REC.mcap", help="recording to summarise")
    ins.add_argument("--json", help="write the summary as JSON")
    ins.set_defaults(handler=_inspect_handler)
