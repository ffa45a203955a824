"""The one `attractor` command. Each subcommand lives in its own module under `cli/`.

A module registers itself with `register(subparsers)`; it imports its heavy dependencies
inside the handler so that `attractor --help` stays fast. Every handler runs inside
`shared.cli.boundary.run_handler`: exit 0 success, 1 ran but no model passed, 2 bad input
or environment (one line, never a traceback).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from cli import bench, bus, controller, dmp, launch, learning, robots, sim, teach, trainer, viewer
from shared.cli.boundary import parse_and_run
from shared.cli.parser import Parser

COMMAND_MODULES = [
    learning,
    dmp,
    bench,
    bus,
    robots,
    sim,
    teach,
    controller,
    trainer,
    viewer,
    launch,
]


def build_parser() -> Parser:
    parser = Parser(
        prog="attractor",
        description="Learn motions from demonstrations as stable dynamical systems.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMAND_MODULES:
        module.register(subparsers)
    return parser


def command_names() -> set[str]:
    """Every subcommand of this build (the launcher starts only services that exist)."""
    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return set(action.choices)


def main(argv: Sequence[str] | None = None) -> int:
    return parse_and_run(build_parser(), lambda args: args.handler(args), argv)


if __name__ == "__main__":
    sys.exit(main())
