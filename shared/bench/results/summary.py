"""The summary: one row per area, its headline figures and a link to its page. Rendered
into docs/results/summary.md with links from the repository's root, for README.md."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from shared.bench.results.data import Results
from shared.bench.results.markdown import table

if TYPE_CHECKING:
    from shared.bench.results.pages import Page

FILE = "summary.md"
FROM_ROOT = "docs/results/"  # summary.md's links, as README.md sees them


def summary_table(results: Results, pages: Sequence[Page], link_prefix: str = "") -> str:
    """| area | headline | page |, a row per page with a headline (its data kept)."""
    rows = []
    for page in pages:
        text = page.headline(results)
        if text:
            rows.append([page.area, text, f"[{page.file}]({link_prefix}{page.file})"])
    return table(["area", "headline", "page"], rows)


def render(results: Results, pages: Sequence[Page]) -> str:
    return (
        "# Results: summary\n\n"
        + summary_table(results, pages, FROM_ROOT)
        + "\n\nThe links are from the repository's root: this table is for README.md;"
        " [README.md](README.md) here has it with links from this folder.\n"
    )
