"""The one `attractor` command. Each subcommand lives in a module of `shared.cli.commands`,
listed in its `COMMANDS` table.

A module registers itself with `register(subparsers)`; it imports its heavy dependencies
inside the handler so that `attractor --help` stays fast. Every handler runs inside
`shared.cli.boundary.parse_and_run`: exit 0 success, 1 ran but no model passed, 2 bad input
or environment (one line, never a traceback).
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

from shared.cli.boundary import parse_and_run
from shared.cli.commands import command_modules
from shared.cli.parser import Parser


def build_parser() -> Parser:
    parser = Parser(
        prog="attractor",
        description="Learn motions from demonstrations as stable dynamical systems.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in command_modules():
        importlib.import_module(f"shared.cli.commands.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    return parse_and_run(build_parser(), lambda args: args.handler(args), argv)


if __name__ == "__main__":
    sys.exit(main())
