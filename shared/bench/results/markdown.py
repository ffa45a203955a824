"""Markdown pieces of the results pages: tables and the numbers in their cells."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from shared.bench.report import fmt

MISSING = "-"


def table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A Markdown table; every row has as many cells as `head`."""
    for row in rows:
        if len(row) != len(head):
            raise ValueError(f"a row of {len(row)} cells under {len(head)} headings: {row}")
    lines = [_row(head), "|" + "---|" * len(head)]
    lines += [_row(row) for row in rows]
    return "\n".join(lines)


def _row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |"


def _finite(value: float | None) -> bool:
    return value is not None and not (isinstance(value, float) and not math.isfinite(value))


def num(value: float | None, digits: int = 3) -> str:
    """`digits` significant digits, as the benches print them (1.8e-04 below 0.001)."""
    if not _finite(value):
        return MISSING
    if abs(value) >= 10**digits:  # no exponent for a large figure: all its whole digits
        return f"{value:.0f}"
    if value == 0 or abs(value) >= 1e-3:
        return f"{value:.{digits}g}"
    return f"{value:.1e}"


def fixed(value: float | None, decimals: int) -> str:
    """`decimals` digits after the point."""
    return f"{value:.{decimals}f}" if _finite(value) else MISSING


def percent(fraction: float | None) -> str:
    """A share as a whole percentage (one decimal when it would read 100 % but is not)."""
    if not _finite(fraction):
        return MISSING
    whole = f"{fraction * 100:.0f}"
    if whole == "100" and fraction < 1:
        return f"{fraction * 100:.1f} %"
    return f"{whole} %"


def seconds(value: float | None) -> str:
    """A duration in the unit that keeps it readable (us, ms or s)."""
    return fmt(value) if _finite(value) else MISSING


def ms(value: float | None, digits: int = 3) -> str:
    """Milliseconds given in milliseconds."""
    return MISSING if not _finite(value) else f"{num(value, digits)} ms"


def mm(metres: float | None, digits: int = 3) -> str:
    """A length given in metres, in millimetres."""
    return MISSING if not _finite(metres) else f"{num(metres * 1e3, digits)} mm"


def yes(flag: bool | None) -> str:
    return MISSING if flag is None else ("yes" if flag else "no")


def count(done: int, total: int) -> str:
    return f"{done}/{total}"


def span(values: Sequence[float], unit: str, digits: int = 3) -> str:
    """`low-high unit` of the values (one value: just it)."""
    shown = [v for v in values if _finite(v)]
    if not shown:
        return MISSING
    low, high = num(min(shown), digits), num(max(shown), digits)
    return f"{low} {unit}" if low == high else f"{low}-{high} {unit}"


def duration(total_s: float | None) -> str:
    """A run's length: `51 s`, `4 min 14 s`."""
    if not _finite(total_s):
        return MISSING
    whole = round(total_s)
    if whole < 60:
        return f"{whole} s"
    return f"{whole // 60} min {whole % 60} s"


@dataclass(frozen=True)
class Block:
    """A table under its heading, one or two sentences reading it, where its numbers come
    from and the command that measures them again."""

    title: str
    table: str
    reading: str
    source: str
    command: str

    def markdown(self, level: int = 2) -> str:
        return "\n\n".join(
            [f"{'#' * level} {self.title}", self.table, self.reading, self.source, self.command]
        )
