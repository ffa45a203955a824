"""Wiring of the recorder: flags, lifecycle, and `shared.bus.recorder` doing the work."""

from __future__ import annotations

import argparse
import json
import logging
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from shared.bus.defaults import DEFAULT_CHUNK_BYTES, DEFAULT_FLUSH_INTERVAL_S
from shared.bus.options import add_bus_arguments, env_default, settings_from_args, setup_logging

log = logging.getLogger("services.recorder")


def default_out() -> str:
    return time.strftime("recordings/attractor-%Y%m%d-%H%M%S.mcap")


def add_arguments(parser: argparse.ArgumentParser, *, out_required: bool) -> None:
    out_default = env_default("--out")
    parser.add_argument(
        "--out",
        required=out_required and out_default is None,
        default=out_default,
        help="MCAP file to write (ATTRACTOR_OUT)"
        + ("" if out_required else "; default recordings/attractor-DATE-TIME.mcap"),
    )
    parser.add_argument(
        "--topics",
        default=env_default("--topics"),
        help="comma-separated key expressions (ATTRACTOR_TOPICS; default PREFIX/**)",
    )
    parser.add_argument(
        "--duration",
        type=float,
        default=env_default("--duration"),
        help="stop after this many seconds (ATTRACTOR_DURATION; default: until SIGTERM)",
    )
    parser.add_argument(
        "--chunk-bytes",
        type=int,
        default=env_default("--chunk-bytes", str(DEFAULT_CHUNK_BYTES)),
        help="MCAP chunk size before compression (ATTRACTOR_CHUNK_BYTES)",
    )
    parser.add_argument(
        "--flush-interval",
        type=float,
        default=env_default("--flush-interval", str(DEFAULT_FLUSH_INTERVAL_S)),
        help="close a chunk at least this often, s: what a crash can lose "
        "(ATTRACTOR_FLUSH_INTERVAL)",
    )
    parser.add_argument("--json", default=None, help="write the recording's counts as JSON")
    add_bus_arguments(parser)


def run(args: argparse.Namespace) -> int:
    # Zenoh and MCAP load here, not when the CLI builds its parser.
    from shared.bus.lifecycle import ServiceContext, run_service
    from shared.bus.recorder import record

    setup_logging(args.log_level)
    out = Path(args.out or default_out())
    if args.out is None:
        out.parent.mkdir(parents=True, exist_ok=True)
    topics = [t.strip() for t in args.topics.split(",") if t.strip()] if args.topics else None
    result: dict[str, object] = {}

    def body(ctx: ServiceContext) -> None:
        stats = record(
            ctx.bus,
            out,
            ctx.stop,
            duration_s=args.duration,
            topics=topics,
            chunk_bytes=args.chunk_bytes,
            flush_interval_s=args.flush_interval,
            on_ready=ctx.ready,
        )
        result.update(asdict(stats), out=str(out))

    code = run_service("recorder", body, settings_from_args(args), ready_at_start=False)
    if args.json and result:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return code


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m services.recorder", description="Record the bus into an MCAP log."
    )
    add_arguments(parser, out_required=False)
    return run(parser.parse_args(argv))
