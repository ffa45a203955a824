"""`attractor viewer`: the live scene in Meshcat (services/viewer)."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    from services.viewer.main import add_arguments, run

    viewer = subparsers.add_parser(
        "viewer", help="the live scene in a browser (Meshcat); prints its URL"
    )
    add_arguments(viewer)
    viewer.set_defaults(handler=run)
