"""Command-line options every bus process shares, each also settable as `ATTRACTOR_<FLAG>`.

`--zenoh-connect` is `ATTRACTOR_ZENOH_CONNECT`, `--log-level` is `ATTRACTOR_LOG_LEVEL`,
and so on: that is how compose files configure services.
"""

from __future__ import annotations

import argparse
import logging
import os
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from shared.bus.settings import BusSettings

LOG_LEVELS = ("DEBUG", "INFO", "WARNING", "ERROR")
LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


def env_name(flag: str) -> str:
    return "ATTRACTOR_" + flag.lstrip("-").upper().replace("-", "_")


def env_default(flag: str, default: Any = None) -> Any:
    """The flag's environment variable if set and not empty (a compose file's `VAR=`),
    else `default` (argparse converts strings)."""
    return os.environ.get(env_name(flag)) or default


def add_env_argument(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    flag: str,
    *,
    default: Any = None,
    **kwargs: Any,
) -> argparse.Action:
    """`parser.add_argument(flag, **kwargs)` with the default `env_default(flag, default)`:
    the flag is named once, so its variable cannot drift from it."""
    return parser.add_argument(flag, default=env_default(flag, default), **kwargs)


def add_bus_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("bus")
    group.add_argument("--prefix", default=None, help="key prefix (ATTRACTOR_PREFIX; attractor)")
    group.add_argument(
        "--zenoh-connect",
        default=None,
        help="comma-separated endpoints to connect to (ATTRACTOR_ZENOH_CONNECT; "
        "tcp/127.0.0.1:7447, the hub)",
    )
    group.add_argument(
        "--zenoh-listen",
        default=None,
        help="comma-separated endpoints to listen on (ATTRACTOR_ZENOH_LISTEN; tcp/127.0.0.1:0)",
    )
    group.add_argument(
        "--zenoh-config",
        default=None,
        help="a Zenoh JSON5 config file used instead (ATTRACTOR_ZENOH_CONFIG)",
    )
    parser.add_argument(
        "--log-level",
        default=env_default("--log-level", "INFO"),
        metavar="{" + ",".join(LOG_LEVELS) + "}",
        type=log_level,
        help="logging level (ATTRACTOR_LOG_LEVEL; INFO)",
    )


def log_level(text: str) -> str:
    """A level name, any case; checked also when it comes from ATTRACTOR_LOG_LEVEL, which
    argparse's `choices` would not."""
    if text.strip().upper() not in LOG_LEVELS:
        raise argparse.ArgumentTypeError(
            f"must be one of {', '.join(LOG_LEVELS)} (ATTRACTOR_LOG_LEVEL too), got {text!r}"
        )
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
    """Environment first, then the flags given on the command line."""
    from shared.bus.settings import BusSettings  # pydantic: not needed for --help

    config = args.zenoh_config or os.environ.get("ATTRACTOR_ZENOH_CONFIG")
    if config and not os.path.isfile(config):
        raise ValueError(f"--zenoh-config {config}: no such file")
    return BusSettings.from_env(
        prefix=args.prefix,
        connect=args.zenoh_connect,
        listen=args.zenoh_listen,
        config_file=args.zenoh_config,
    )


def setup_logging(level: str) -> None:
    logging.basicConfig(level=level, format=LOG_FORMAT, force=True)
