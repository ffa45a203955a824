"""`attractor controller`: the 50 Hz GMR + inverse-kinematics loop (services.controller)."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    from services.controller.main import add_arguments, run

    controller = subparsers.add_parser(
        "controller",
        help="drive robots to their targets with a learned model "
        "(--robot NAME --model-file PATH | --model NAME@ALIAS)",
    )
    add_arguments(controller)
    controller.set_defaults(handler=run)
