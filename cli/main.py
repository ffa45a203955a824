"""The one `attractor` command. Each subcommand lives in its own module under `cli/`.

A module registers itself with `register(subparsers)`; it imports its heavy dependencies
inside the handler so that `attractor --help` stays fast.

Exit codes: 0 success; 1 the command ran and no model passed (`fit`, `demo`) or a service
failed while running; 2 bad input or environment, always one line on stderr naming the
problem, never a traceback (ATTRACTOR_DEBUG=1 shows one for an unexpected error).
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Sequence

from cli import bench, bus, learning
from cli.parser import Parser

COMMAND_MODULES = [learning, bench, bus]


def build_parser() -> Parser:
    parser = Parser(
        prog="attractor",
        description="Learn motions from demonstrations as stable dynamical systems.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMAND_MODULES:
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    previous = _interrupt_on_sigterm()
    try:
        return int(args.handler(args) or 0)
    except KeyboardInterrupt:
        # Temporary files are removed by the `finally` of whoever made them.
        print("interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, MemoryError, RecursionError) as error:
        if os.environ.get("ATTRACTOR_DEBUG"):
            raise
        return fail(describe(error))
    except Exception as error:  # a bug, still not a traceback for the user
        if os.environ.get("ATTRACTOR_DEBUG"):
            raise
        return fail(f"unexpected {describe(error)} (ATTRACTOR_DEBUG=1 shows where)")
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def describe(error: BaseException) -> str:
    """One line for an error: an OSError's file and reason, else the message."""
    if isinstance(error, OSError) and error.strerror:
        where = f"{error.filename}: " if error.filename else ""
        return f"{where}{error.strerror}"
    if isinstance(error, MemoryError):
        return "out of memory (a smaller --steps, --mesh or data set?)"
    text = str(error).strip().splitlines()
    name = type(error).__name__
    if not text:
        return name
    return text[0] if isinstance(error, ValueError) else f"{name}: {text[0]}"


def fail(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return 2


def _interrupt_on_sigterm():
    """SIGTERM as Ctrl-C, so `finally` blocks (temporary files) run; services that install
    their own handlers (run_service) replace this one."""

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    try:
        return signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread (an embedding program): leave signals alone
        return None


if __name__ == "__main__":
    sys.exit(main())
