"""Argument types that check every number when the command line is parsed.

`type=number(gt=0)`, `type=integer(ge=1, le=10**8)` and `type=vector` refuse NaN,
infinity, text and values out of range with argparse's one-line error (exit 2), so no
command starts work on a value it cannot use. They also apply to a value taken from
`ATTRACTOR_<FLAG>` (`shared.cli.parser.Parser` converts it with the flag's type).
On/off values are read by `shared.switches.on_off`, for flags and the bus alike.
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable

_SEPARATORS = re.compile(r"[,\s]+")


def _bounds(ge, gt, le, lt) -> tuple[Callable[[float], bool], str]:
    tests, words = [], []
    if ge is not None:
        tests.append(lambda v: v >= ge)
        words.append(f">= {ge:g}")
    if gt is not None:
        tests.append(lambda v: v > gt)
        words.append(f"> {gt:g}")
    if le is not None:
        tests.append(lambda v: v <= le)
        words.append(f"<= {le:g}")
    if lt is not None:
        tests.append(lambda v: v < lt)
        words.append(f"< {lt:g}")
    return (lambda v: all(test(v) for test in tests)), " and ".join(words)


def number(*, ge=None, gt=None, le=None, lt=None) -> Callable[[str], float]:
    """A finite float within the given bounds."""
    within, bounds = _bounds(ge, gt, le, lt)
    wanted = "a finite number" + (f" {bounds}" if bounds else "")

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {wanted}, got {text!r}") from None
        if not math.isfinite(value) or not within(value):
            raise argparse.ArgumentTypeError(f"must be {wanted}, got {text!r}")
        return value

    parse.__name__ = "number"  # argparse names the type in some messages
    return parse


def integer(*, ge=None, gt=None, le=None, lt=None) -> Callable[[str], int]:
    """A whole number within the given bounds (`1e3` and `12.0` are accepted as 1000, 12)."""
    within, bounds = _bounds(ge, gt, le, lt)
    wanted = "a whole number" + (f" {bounds}" if bounds else "")

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            try:
                real = float(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"must be {wanted}, got {text!r}") from None
            if not (math.isfinite(real) and real.is_integer()):
                raise argparse.ArgumentTypeError(f"must be {wanted}, got {text!r}") from None
            value = int(real)
        if not within(value):
            raise argparse.ArgumentTypeError(f"must be {wanted}, got {text!r}")
        return value

    parse.__name__ = "integer"
    return parse


def vector(text: str) -> tuple[float, ...]:
    """X1,...,Xd: finite numbers separated by commas (or spaces); `-5,3` is typed as is."""
    parts = [part for part in _SEPARATORS.split(text.strip()) if part]
    if not parts:
        raise argparse.ArgumentTypeError("must be comma-separated numbers X1,...,Xd, got ''")
    try:
        values = tuple(float(part) for part in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers X1,...,Xd, got {text!r}"
        ) from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"has a NaN or infinite value: {text!r}")
    return values
