"""Command-line options every bus process shares.

Like every flag, each is also settable as its `ATTRACTOR_<FLAG>` (`shared.cli.parser`):
`--zenoh-connect` is `ATTRACTOR_ZENOH_CONNECT`, `--log-level` is `ATTRACTOR_LOG_LEVEL`,
and so on: that is how compose files configure services.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import TYPE_CHECKING

from shared.cli.network import check_endpoints_free, connect_endpoints, listen_endpoints
from shared.cli.parser import Help
from shared.cli.paths import UsageError, check_files

if TYPE_CHECKING:
    from shared.bus.settings import BusSettings

LOG_LEVELS = ("DEBUG", "INFO", "WARNING", "ERROR")
DEFAULT_LOG_LEVEL = "INFO"
LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"
SETTINGS = "shared.bus.settings:BusSettings"  # the owner of the bus flags' defaults


def add_bus_arguments(parser: argparse.ArgumentParser) -> None:
    """The bus flags: None when not given, so that `BusSettings` applies its own defaults
    (and the bus's own variables, ATTRACTOR_ZENOH_MODE and ATTRACTOR_HUB_FALLBACK)."""
    group = parser.add_argument_group("bus")
    group.add_argument("--prefix", help=Help("key prefix", owner=f"{SETTINGS}.prefix"))
    group.add_argument(
        "--zenoh-connect",
        type=connect_endpoints,
        metavar="ENDPOINTS",
        help=Help("comma-separated endpoints to connect to, the hub", owner=f"{SETTINGS}.connect"),
    )
    group.add_argument(
        "--zenoh-listen",
        type=listen_endpoints,
        metavar="ENDPOINTS",
        help=Help(
            "comma-separated endpoints to listen on (port 0: a free one)",
            owner=f"{SETTINGS}.listen",
        ),
    )
    group.add_argument("--zenoh-config", help="a Zenoh JSON5 config file used instead")
    parser.add_argument(
        "--log-level",
        default=DEFAULT_LOG_LEVEL,
        metavar="{" + ",".join(LOG_LEVELS) + "}",
        type=log_level,
        help="logging level",
    )


def log_level(text: str) -> str:
    """A level name, any case."""
    if text.strip().upper() not in LOG_LEVELS:
        raise argparse.ArgumentTypeError(f"must be one of {', '.join(LOG_LEVELS)}, got {text!r}")
    return text.strip().upper()


def key_expressions(text: str) -> list[str]:
    """Comma-separated Zenoh key expressions, each checked (`a//b` and `a?b` are not)."""
    import zenoh

    keys = [key.strip() for key in text.split(",") if key.strip()]
    if not keys:
        raise argparse.ArgumentTypeError(f"no key expression in {text!r}")
    for key in keys:
        try:
            zenoh.KeyExpr(key)
        except zenoh.ZError as error:
            reason = str(error).split(" at /")[0].split(": ", 1)[-1]
            raise argparse.ArgumentTypeError(f"{key!r} is not a key expression: {reason}") from None
    return keys


def settings_from_args(args: argparse.Namespace) -> BusSettings:
    """The bus's own variables (`BusSettings.from_env`), then the flags, which hold their
    own variables already (the parser's); UsageError for a config file that Zenoh cannot
    read or a listening port that is taken, before any session opens."""
    from shared.bus.settings import BusSettings  # pydantic: not needed for --help

    settings = BusSettings.from_env(
        prefix=args.prefix,
        connect=args.zenoh_connect,
        listen=args.zenoh_listen,
        config_file=args.zenoh_config,
    )
    if settings.config_file is not None:
        check_zenoh_config(settings.config_file)
    if args.zenoh_listen:
        check_endpoints_free("--zenoh-listen", args.zenoh_listen)
    return settings


def check_zenoh_config(path: Path) -> None:
    """A readable file that Zenoh reads as its configuration (JSON5)."""
    import zenoh

    check_files({"--zenoh-config": path})
    try:
        zenoh.Config.from_file(str(path))
    except zenoh.ZError as error:
        reason = " ".join(str(error).split(" at /")[0].split())  # JSON5 errors span lines
        raise UsageError(f"--zenoh-config {path}: not a Zenoh configuration ({reason})") from None


def setup_logging(level: str) -> None:
    logging.basicConfig(level=level, format=LOG_FORMAT, force=True)
