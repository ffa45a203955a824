"""The figures a page shows: PNGs kept under docs/img/, drawn by the bench whose JSON the
page renders (each bench writes them into its --out-dir; docs/img/ holds copies)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import PurePosixPath


@dataclass(frozen=True)
class Figure:
    path: str  # from the repository's root: docs/img/AREA/NAME.png
    caption: str
    drawn_as: str = ""  # the bench's own file name when it differs from NAME.png
    inline: bool = True  # shown on the page; else a link

    @property
    def link(self) -> str:
        """The path from docs/results/, where the pages are."""
        return "../" + str(PurePosixPath(self.path).relative_to("docs"))

    @property
    def name(self) -> str:
        return PurePosixPath(self.path).name


def figures(items: Sequence[Figure], command: str) -> str:
    """The images, the links and a line naming the command that draws them."""
    lines = [f"![{f.caption}]({f.link})" for f in items if f.inline]
    links = [f"[{f.caption}]({f.link})" for f in items if not f.inline]
    if links:
        lines.append("Also: " + "; ".join(links) + ".")
    renamed = [f"`{f.drawn_as}` is `{f.name}`" for f in items if f.drawn_as]
    note = f"Drawn by `{command}`" + (f" ({', '.join(renamed)})" if renamed else "")
    lines.append(note + "; the PNGs are kept apart from the JSON and may be from an earlier run.")
    return "\n\n".join(lines)
