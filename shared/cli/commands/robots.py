"""`attractor robots [--json PATH]`: the robot catalogue as a table (or JSON)."""

from __future__ import annotations

import argparse
import sys

from shared.cli.names import ROBOT
from shared.cli.paths import check_files, write_json


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("robots", help="the robot catalogue (joints, limits, sources)")
    parser.add_argument("--json", metavar="PATH", help="write the catalogue as JSON")
    parser.add_argument("--robot", type=ROBOT, help="only this robot")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from shared.robots.catalogue import describe, get_robot, robot_names

    check_files(outputs={"--json": args.json})
    names = [args.robot] if args.robot else robot_names()
    try:
        entries = [describe(get_robot(name)) for name in names]
    except ValueError as error:  # UnknownRobotError, URDFError
        print(f"error: {error}", file=sys.stderr)
        return 2
    for entry in entries:
        print(_table(entry))
    if args.json:
        write_json(args.json, entries)
    return 0


def _table(entry: dict) -> str:
    lines = [
        f"{entry['name']}: {entry['dof']} DOF, end effector {entry['ee_link']}",
        f"  urdf   {entry['urdf']}",
        f"  source {entry['source']}",
        f"  {'joint':32s} {'lower':>8s} {'upper':>8s} {'vel':>7s} {'effort':>8s}",
    ]
    for j in entry["joints"]:
        lines.append(
            f"  {j['name']:32s} {j['lower']:8.3f} {j['upper']:8.3f} {j['velocity']:7.3f}"
            f" {j['effort']:8.3g}"
        )
    return "\n".join(lines) + "\n"
