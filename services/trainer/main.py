"""Wiring of the trainer: flags, the registry, the executor, the bus, and uvicorn."""

from __future__ import annotations

import argparse
import logging
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from shared.bus.defaults import DEFAULT_TRAINER_HOST, DEFAULT_TRAINER_PORT
from shared.cli.boundary import EXIT_FAILED, fail, parse_and_run
from shared.cli.bus_options import add_bus_arguments, settings_from_args, setup_logging
from shared.cli.network import check_port_free
from shared.cli.parser import Help, Parser, given
from shared.cli.paths import check_folder
from shared.cli.values import PORT, integer, number
from shared.registry.lock import FolderInUseError, FolderLock

if TYPE_CHECKING:
    from shared.bus.lifecycle import ServiceContext

log = logging.getLogger("services.trainer")

SETTINGS = "services.trainer.dependencies:TrainerSettings"  # the owner of the request limits


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--host",
        default=DEFAULT_TRAINER_HOST,
        help="address to bind (127.0.0.1: this machine only)",
    )
    parser.add_argument("--port", type=PORT, default=DEFAULT_TRAINER_PORT, help="HTTP port")
    parser.add_argument("--data-dir", default="trainer-data", help="registry and artifacts")
    parser.add_argument(
        "--executor",
        type=executor_spec,
        default="process",
        help="'process' (a local pool) or dask://HOST:PORT",
    )
    parser.add_argument(
        "--workers",
        type=integer(ge=1, le=1024),
        help=Help("local pool size", "the number of cores"),
    )
    parser.add_argument(
        "--max-queued",
        type=integer(ge=0, le=10**6),
        help=Help(
            "jobs waiting for a worker before new ones get 429",
            owner="shared.training.runner:JobRunner.max_queued",
        ),
    )
    parser.add_argument(
        "--max-upload-mb",
        type=number(gt=0, le=100_000),
        help=Help("largest request body, MB", owner=f"{SETTINGS}.max_upload_mb"),
    )
    parser.add_argument(
        "--max-samples",
        type=integer(ge=1, le=10**9),
        help=Help("most samples in one dataset", owner=f"{SETTINGS}.max_samples"),
    )
    parser.add_argument(
        "--token", help="require 'Authorization: Bearer TOKEN' on every mutating endpoint"
    )
    add_bus_arguments(parser)


def executor_spec(text: str) -> str:
    """`process` or `dask://HOST:PORT` (the scheduler's port, 1-65535)."""
    if text == "process":
        return text
    address = text.removeprefix("dask://")
    host, _, port = address.rpartition(":")
    if text.startswith("dask://") and host and port.isdigit() and 1 <= int(port) <= 65535:
        return text
    raise argparse.ArgumentTypeError(f"must be 'process' or dask://HOST:PORT, got {text!r}")


def run(args: argparse.Namespace) -> int:
    from shared.bus.lifecycle import run_service

    setup_logging(args.log_level)
    # Before the bus opens: the bus's own settings, the registry's folder, the HTTP port.
    settings = settings_from_args(args)
    check_folder("--data-dir", args.data_dir)
    check_port_free(f"--host {args.host} --port {args.port}", args.host, args.port)
    # One trainer per data folder: a second one would number versions over the first's.
    # Taken after the checks of bad input, which leave no folder behind.
    try:
        lock = FolderLock(Path(args.data_dir)).acquire()
    except FolderInUseError as error:
        return fail(str(error), EXIT_FAILED)
    try:
        return run_service("trainer", lambda ctx: serve(ctx, args), settings, ready_at_start=False)
    finally:
        lock.release()


def serve(ctx: ServiceContext, args: argparse.Namespace) -> None:
    import uvicorn

    from services.trainer.app import TrainerSettings, create_app
    from shared.distribution import ModelAnnouncer, ServedModel, serve_datasets, serve_models
    from shared.registry.names import check_name
    from shared.registry.provenance import code_version
    from shared.registry.records import AliasInfo, VersionInfo
    from shared.registry.store import NotFoundError, Registry
    from shared.training.datasets import load_canonical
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

    def demo_paths(data_hash: str) -> list | None:
        # A dataset's id is its content hash's head: the hash a model file names.
        try:
            info = registry.get_dataset(data_hash[:16])
            if info.content_hash != data_hash:
                return None
            return [d.x.tolist() for d in load_canonical(registry.dataset_content(info.id))]
        except (ValueError, NotFoundError, OSError):
            return None

    runner = JobRunner(
        registry,
        executor,
        code_version(),
        on_version=on_version,
        **given(max_queued=args.max_queued),
    )
    runner.start()
    queryable = serve_models(ctx.bus, lookup)
    datasets = serve_datasets(ctx.bus, demo_paths)  # for the drawings of a model's scene
    settings = TrainerSettings(
        **given(
            max_upload_bytes=None
            if args.max_upload_mb is None
            else int(args.max_upload_mb * 2**20),
            max_samples=args.max_samples,
            token=args.token or None,
        )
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
        datasets.undeclare()
        registry.close()


def main(argv: Sequence[str] | None = None) -> int:
    parser = Parser(
        prog="python -m services.trainer",
        description="The trainer: a REST API that fits, versions and publishes models.",
    )
    add_arguments(parser)
    return parse_and_run(parser, run, argv)
