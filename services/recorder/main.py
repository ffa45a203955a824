"""Wiring of the recorder: flags, lifecycle, and `shared.bus.recorder` doing the work."""

from __future__ import annotations

import argparse
import logging
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from shared.bus.defaults import DEFAULT_CHUNK_BYTES, DEFAULT_FLUSH_INTERVAL_S
from shared.cli.boundary import parse_and_run
from shared.cli.bus_options import (
    add_bus_arguments,
    key_expressions,
    settings_from_args,
    setup_logging,
)
from shared.cli.parser import Help, Parser, given
from shared.cli.paths import check_files, write_json
from shared.cli.values import integer, number

log = logging.getLogger("services.recorder")


DEFAULT_OUT = "recordings/attractor-%Y%m%d-%H%M%S.mcap"  # strftime: the start's date, time


def default_out() -> str:
    return time.strftime(DEFAULT_OUT)


def add_arguments(parser: argparse.ArgumentParser, *, out_required: bool) -> None:
    parser.add_argument(
        "--out",
        required=out_required,
        help=Help("MCAP file to write", None if out_required else DEFAULT_OUT),
    )
    parser.add_argument(
        "--force", action="store_true", help="replace an existing recording at --out"
    )
    parser.add_argument(
        "--topics",
        type=key_expressions,
        help=Help("comma-separated key expressions", "PREFIX/**"),
    )
    parser.add_argument(
        "--duration",
        type=number(gt=0),
        help=Help("stop after this many seconds", "until SIGTERM"),
    )
    parser.add_argument(
        "--chunk-bytes",
        type=integer(ge=1, le=2**31),
        help=Help("MCAP chunk size before compression", DEFAULT_CHUNK_BYTES),
    )
    parser.add_argument(
        "--flush-interval",
        type=number(gt=0, le=3600),
        help=Help(
            "close a chunk at least this often, s: what a crash can lose",
            DEFAULT_FLUSH_INTERVAL_S,
        ),
    )
    parser.add_argument("--json", help="write the recording's counts as JSON")
    add_bus_arguments(parser)


def run(args: argparse.Namespace) -> int:
    # Zenoh and MCAP load here, not when the CLI builds its parser.
    from shared.bus.lifecycle import ServiceContext, run_service
    from shared.bus.recorder import record

    setup_logging(args.log_level)
    out = Path(args.out or default_out())
    # Before the bus opens: an existing recording is kept, --json must not be the log.
    check_files(outputs={"--out": out, "--json": args.json}, keep=["--out"], force=args.force)
    out.parent.mkdir(parents=True, exist_ok=True)
    topics = args.topics
    result: dict[str, object] = {}

    def body(ctx: ServiceContext) -> None:
        stats = record(
            ctx.bus,
            out,
            ctx.stop,
            duration_s=args.duration,
            topics=topics,
            on_ready=ctx.ready,
            **given(chunk_bytes=args.chunk_bytes, flush_interval_s=args.flush_interval),
        )
        result.update(asdict(stats), out=str(out))

    code = run_service("recorder", body, settings_from_args(args), ready_at_start=False)
    if args.json and result:
        write_json(args.json, result)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    parser = Parser(
        prog="python -m services.recorder", description="Record the bus into an MCAP log."
    )
    add_arguments(parser, out_required=False)
    return parse_and_run(parser, run, argv)
