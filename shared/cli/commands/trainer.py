"""`attractor trainer`: the REST API that fits, versions and publishes models."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    from services.trainer.main import add_arguments, run

    parser = subparsers.add_parser(
        "trainer", help="the trainer service: fit, version and publish models over REST"
    )
    add_arguments(parser)
    parser.set_defaults(handler=run)
