"""`attractor bench NAME`: the benchmarks of `shared.bench`, each registering its own
subcommand (the list is `shared.bench.BENCHES`)."""

from __future__ import annotations

import argparse
import importlib


def register(subparsers: argparse._SubParsersAction) -> None:
    from shared.bench import BENCHES

    parser = subparsers.add_parser("bench", help=f"run a benchmark ({', '.join(BENCHES)})")
    bench_subparsers = parser.add_subparsers(dest="bench", required=True, metavar="BENCH")
    for module in BENCHES.values():
        importlib.import_module(f"shared.bench.{module}").register(bench_subparsers)
