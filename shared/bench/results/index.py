"""docs/results/README.md: the summary, the pages and the data they are rendered from."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from shared.bench.results.data import SOURCES, Results
from shared.bench.results.markdown import table
from shared.bench.results.summary import summary_table

if TYPE_CHECKING:
    from shared.bench.results.pages import Page

FILE = "README.md"


def _commit(result: dict) -> str:
    version = result.get("code_version") or result.get("code") or {}
    return f"`{version['commit'][:7]}`" if version.get("commit") else "not recorded"


def _data(bench: str, results: Results) -> str:
    name = f"`data/{bench}.json`"
    return f"[{name}](data/{bench}.json)" if results.has(bench) else f"{name} (not kept)"


def render(results: Results, pages: Sequence[Page]) -> str:
    page_rows = [
        [f"[{p.title}]({p.file})", ", ".join(_data(b, results) for b in p.data)] for p in pages
    ]
    data_rows = [
        [
            _data(bench, results),
            f"`{command}` (its flags: under the page's table)",
            _commit(results.get(bench)) if results.has(bench) else "-",
        ]
        for bench, command in SOURCES.items()
    ]
    return (
        "\n\n".join(
            [
                "# Results",
                "Every table here is rendered from the benches' JSON in `data/` (one file per"
                " bench, its newest full run): `attractor bench report` writes the pages again,"
                " `attractor bench report --check` fails when a page is not what its data"
                " renders. Each page names the exact command under each table.",
                summary_table(results, pages),
                "## Pages",
                table(["page", "rendered from"], page_rows),
                "## Data",
                table(["file", "written by", "commit"], data_rows),
            ]
        )
        + "\n"
    )
