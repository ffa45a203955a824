"""Formatting of the bench's figures for the table."""

from __future__ import annotations


def fmt(seconds: float | None) -> str:
    """A duration in the unit that keeps it readable (us, ms or s)."""
    if seconds is None:
        return "-"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    if seconds < 1:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"
