"""`attractor bench report [--data DIR] [--out DIR] [--check]`: the results pages rendered
from the benches' JSON (docs/results/data/ -> docs/results/*.md); `--check` renders them in
memory and exits 1 when a committed page differs (a diff on stdout)."""

from __future__ import annotations

import argparse
import difflib
from pathlib import Path

from shared.bench.provenance import log
from shared.bench.results.data import DATA_DIR, load
from shared.bench.results.pages import differing, render_all, write_all
from shared.cli.paths import UsageError, check_folder, write_text

OUT_DIR = DATA_DIR.parent
DIFF_LINES = 40  # of each differing page, in --check's output


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("report", help="render docs/results/*.md from the benches' JSON")
    p.add_argument("--data", default=str(DATA_DIR), help=f"the JSON (default {DATA_DIR})")
    p.add_argument("--out", default=str(OUT_DIR), help=f"the pages (default {OUT_DIR})")
    p.add_argument(
        "--check", action="store_true", help="write nothing; exit 1 if a page is out of date"
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    data, out = Path(args.data), Path(args.out)
    if not data.is_dir():
        raise UsageError(f"--data {data}: not a folder")
    try:
        pages = render_all(load(data))
    except ValueError as error:
        raise UsageError(str(error)) from None
    if args.check:
        stale = differing(out, pages)
        for name in stale:
            print(_diff(out / name, pages[name]))
        if stale:
            log(f"out of date in {out}: {', '.join(stale)} (run `attractor bench report`)")
            return 1
        print(f"{out}: {len(pages)} pages, each what {data} renders")
        return 0
    check_folder("--out", out)
    write_all(out, pages, write_text)
    print(f"wrote {len(pages)} pages to {out}: {', '.join(pages)}")
    return 0


def _diff(path: Path, text: str) -> str:
    old = path.read_text(encoding="utf-8").splitlines() if path.is_file() else []
    lines = list(difflib.unified_diff(old, text.splitlines(), str(path), "rendered", lineterm=""))
    more = len(lines) - DIFF_LINES
    return "\n".join(lines[:DIFF_LINES] + ([f"... {more} more lines"] if more > 0 else []))
