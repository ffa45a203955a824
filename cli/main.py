"""The one `attractor` command. Each subcommand lives in its own module under `cli/`.

A module registers itself with `register(subparsers)`; it imports its heavy dependencies
inside the handler so that `attractor --help` stays fast.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from cli import bench, bus, controller, learning, robots, sim, teach

COMMAND_MODULES = [learning, bench, bus, robots, sim, teach, controller]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="attractor",
        description="Learn motions from demonstrations as stable dynamical systems.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMAND_MODULES:
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.handler(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
