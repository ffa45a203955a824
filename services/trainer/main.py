"""Wiring of the trainer: flags, the registry, the executor, the bus, and uvicorn."""

from __future__ import annotations

import argparse
import logging
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from shared.bus.options import (
    add_bus_arguments,
    add_env_argument,
    settings_from_args,
    setup_logging,
)
from shared.cli.boundary import parse_and_run
from shared.cli.parser import Parser

if TYPE_CHECKING:
    from shared.bus.lifecycle import ServiceContext

log = logging.getLogger("services.trainer")

DEFAULT_PORT = 8000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_env_argument(
        parser,
        "--host",
        default="127.0.0.1",
        help="address to bind (ATTRACTOR_HOST; 127.0.0.1: this machine only)",
    )
    add_env_argument(
        parser,
        "--port",
        type=int,
        default=str(DEFAULT_PORT),
        help=f"HTTP port (ATTRACTOR_PORT; {DEFAULT_PORT})",
    )
    add_env_argument(
        parser,
        "--data-dir",
        default="trainer-data",
        help="registry and artifacts (ATTRACTOR_DATA_DIR; ./trainer-data)",
    )
    add_env_argument(
        parser,
        "--executor",
        default="process",
        help="'process' (a local pool) or dask://HOST:PORT (ATTRACTOR_EXECUTOR; process)",
    )
    add_env_argument(
        parser,
        "--workers",
        type=int,
        help="local pool size (ATTRACTOR_WORKERS; the number of cores)",
    )
    add_env_argument(
        parser,
        "--max-queued",
        type=int,
        default="16",
        help="jobs waiting for a worker before new ones get 429 (ATTRACTOR_MAX_QUEUED; 16)",
    )
    add_env_argument(
        parser,
        "--max-upload-mb",
        type=float,
        default="50",
        help="largest request body, MB (ATTRACTOR_MAX_UPLOAD_MB; 50)",
    )
    add_env_argument(
        parser,
        "--max-samples",
        type=int,
        default="1000000",
        help="most samples in one dataset (ATTRACTOR_MAX_SAMPLES; 1000000)",
    )
    add_env_argument(
        parser,
        "--token",
        help="require 'Authorization: Bearer TOKEN' on every mutating endpoint (ATTRACTOR_TOKEN)",
    )
    add_bus_arguments(parser)


def run(args: argparse.Namespace) -> int:
    from shared.bus.lifecycle import run_service

    setup_logging(args.log_level)
    if args.max_upload_mb <= 0 or args.max_queued < 0 or (args.workers or 1) < 1:
        log.error("--max-upload-mb must be > 0, --max-queued >= 0 and --workers >= 1")
        return 2
    if not (args.executor == "process" or args.executor.startswith("dask://")):
        log.error("--executor must be 'process' or dask://HOST:PORT, not %r", args.executor)
        return 2
    return run_service(
        "trainer", lambda ctx: serve(ctx, args), settings_from_args(args), ready_at_start=False
    )


def serve(ctx: ServiceContext, args: argparse.Namespace) -> None:
    import uvicorn

    from services.trainer.app import TrainerSettings, create_app
    from shared.distribution import ModelAnnouncer, ServedModel, serve_models
    from shared.registry.names import check_name
    from shared.registry.provenance import code_version
    from shared.registry.records import AliasInfo, VersionInfo
    from shared.registry.store import NotFoundError, Registry
    from shared.training.executors import make_executor
    from shared.training.runner import JobRunner

    registry = Registry(Path(args.data_dir))
    executor = make_executor(args.executor, args.workers)
    announcer = ModelAnnouncer(ctx.bus)

    def on_version(version: VersionInfo, alias: AliasInfo | None) -> None:
        announcer.announce(version.name, version.version, "published", data_hash=version.data_hash)
        if alias is not None:
            announcer.announce(
                version.name, version.version, "aliased", alias.alias, version.data_hash
            )

    def lookup(name: str, ref: str) -> ServedModel | None:
        try:
            check_name(name)
            version = registry.resolve(name, ref)
            return ServedModel(registry.artifact(name, version), version)
        except (ValueError, NotFoundError):
            return None

    runner = JobRunner(registry, executor, code_version(), args.max_queued, on_version)
    runner.start()
    queryable = serve_models(ctx.bus, lookup)
    settings = TrainerSettings(
        max_upload_bytes=int(args.max_upload_mb * 2**20),
        max_samples=args.max_samples,
        token=args.token or None,
    )
    app = create_app(
        registry, runner, settings, announcer, bus_ok=lambda: not ctx.bus.session.is_closed()
    )
    config = uvicorn.Config(
        app, host=args.host, port=args.port, log_config=None, timeout_graceful_shutdown=1
    )
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, name="http", daemon=True)
    thread.start()
    try:
        while not server.started:
            if not thread.is_alive():
                raise RuntimeError(f"could not serve HTTP on {args.host}:{args.port}")
            time.sleep(0.05)
        log.info(
            "trainer on http://%s:%d (data %s, %s)",
            args.host,
            args.port,
            args.data_dir,
            executor.description,
        )
        ctx.ready()
        while not ctx.stop.wait(0.2):
            if not thread.is_alive():
                raise RuntimeError("the HTTP server stopped")
    finally:
        server.should_exit = True
        thread.join(timeout=1.0)
        runner.close()
        executor.close()
        queryable.undeclare()
        registry.close()


def main(argv: Sequence[str] | None = None) -> int:
    parser = Parser(
        prog="python -m services.trainer",
        description="The trainer: a REST API that fits, versions and publishes models.",
    )
    add_arguments(parser)
    return parse_and_run(parser, run, argv)
