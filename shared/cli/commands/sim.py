"""`attractor simulator | tracker`: the PyBullet simulator and the target tracker services.

Heavy imports (PyBullet, Zenoh) happen inside the services' `run` so that `attractor
--help` stays fast.
"""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    from services.simulator.main import add_arguments as add_simulator_arguments
    from services.simulator.main import run as simulator_run
    from services.tracker.main import add_arguments as add_tracker_arguments
    from services.tracker.main import run as tracker_run

    simulator = subparsers.add_parser(
        "simulator", help="simulate robots in PyBullet on the bus (--robot NAME, --lockstep)"
    )
    add_simulator_arguments(simulator)
    simulator.set_defaults(handler=simulator_run)

    tracker = subparsers.add_parser(
        "tracker", help="publish target poses: a scenario (static, shifts, ...) or a camera"
    )
    add_tracker_arguments(tracker)
    tracker.set_defaults(handler=tracker_run)
