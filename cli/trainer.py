"""`attractor trainer`: the REST API that fits, versions and publishes models."""

from __future__ import annotations

import argparse


def _handler(args: argparse.Namespace) -> int:
    from services.trainer.main import run

    return run(args)


def register(subparsers: argparse._SubParsersAction) -> None:
    from services.trainer.main import add_arguments

    parser = subparsers.add_parser(
        "trainer", help="the trainer service: fit, version and publish models over REST"
    )
    add_arguments(parser)
    parser.set_defaults(handler=_handler)
