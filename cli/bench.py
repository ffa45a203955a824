"""`attractor bench NAME`: benchmarks, each in its own module under `bench/`.

A bench module provides `register(subparsers)` adding its own subcommand. Benchmarks are
not tests: they report figures (and ratios against a baseline run side by side).
"""

from __future__ import annotations

import argparse
import importlib

# Module names under `bench/`; each registers one `attractor bench NAME` subcommand.
BENCH_MODULES: list[str] = [
    "runtime",
    "lasa",
    "bus",
    "systems",
    "dmp",
    "kinematics",
    "sim",
    "trainer",
    "tasks",
]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("bench", help=f"run a benchmark ({', '.join(BENCH_MODULES)})")
    bench_subparsers = parser.add_subparsers(dest="bench", required=True, metavar="BENCH")
    for name in BENCH_MODULES:
        importlib.import_module(f"bench.{name}").register(bench_subparsers)
