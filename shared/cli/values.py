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


def _show(bound: float) -> str:
    return str(bound) if isinstance(bound, int) else f"{bound:g}"


def _bounds(ge, gt, le, lt) -> tuple[Callable[[float], bool], str]:
    tests, words = [], []
    if ge is not None:
        tests.append(lambda v: v >= ge)
        words.append(f">= {_show(ge)}")
    if gt is not None:
        tests.append(lambda v: v > gt)
        words.append(f"> {_show(gt)}")
    if le is not None:
        tests.append(lambda v: v <= le)
        words.append(f"<= {_show(le)}")
    if lt is not None:
        tests.append(lambda v: v < lt)
        words.append(f"< {_show(lt)}")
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


def vector_of(size: int, metavar: str = "X,Y,Z") -> Callable[[str], tuple[float, ...]]:
    """A `vector` of exactly `size` finite numbers (a position: `X,Y,Z`)."""

    def parse(text: str) -> tuple[float, ...]:
        values = vector(text)
        if len(values) != size:
            raise argparse.ArgumentTypeError(
                f"must be {size} numbers {metavar}, got {len(values)}: {text!r}"
            )
        return values

    parse.__name__ = "vector"
    return parse


def vectors_of(size: int, metavar: str = "X,Y,Z") -> Callable[[str], list[tuple[float, ...]]]:
    """Several vectors of `size` numbers separated by `;` (`X,Y,Z;X,Y,Z`)."""
    one = vector_of(size, metavar)

    def parse(text: str) -> list[tuple[float, ...]]:
        parts = [part for part in text.split(";") if part.strip()]
        if not parts:
            raise argparse.ArgumentTypeError(f"must be {metavar};{metavar};..., got {text!r}")
        return [one(part) for part in parts]

    parse.__name__ = "vectors"
    return parse


PORT = integer(ge=1, le=65535)  # a TCP port to bind or connect to (0 is "any" to the OS)


def dimensions(*, least: int = 1, most: int = 8192) -> Callable[[str], tuple[int, int]]:
    """WIDTHxHEIGHT in pixels, each within [least, most]."""
    side = integer(ge=least, le=most)

    def parse(text: str) -> tuple[int, int]:
        width, x, height = text.strip().lower().partition("x")
        try:
            if not x:
                raise argparse.ArgumentTypeError("")
            return side(width), side(height)
        except argparse.ArgumentTypeError:
            raise argparse.ArgumentTypeError(
                f"must be WIDTHxHEIGHT, each {least}-{most} pixels, got {text!r}"
            ) from None

    parse.__name__ = "dimensions"
    return parse


def known(what: str, names: str, *, plural: str | None = None) -> Callable[[str], str]:
    """One of the names `names` gives ("module:function", imported only when a value is
    read, so that building the parser stays fast); the message lists them all."""

    def parse(text: str) -> str:
        valid = _names(names)
        if text not in valid:
            raise argparse.ArgumentTypeError(
                f"unknown {what} {text!r}; known {plural or what + 's'}: {', '.join(valid)}"
            )
        return text

    parse.__name__ = what
    return parse


def known_list(what: str, names: str, *, plural: str | None = None) -> Callable[[str], list[str]]:
    """Comma-separated names, each one of `names` (see `known`); none is an error."""
    one = known(what, names, plural=plural)

    def parse(text: str) -> list[str]:
        items = [item.strip() for item in text.split(",") if item.strip()]
        if not items:
            raise argparse.ArgumentTypeError(f"must name at least one {what}, got {text!r}")
        return [one(item) for item in items]

    parse.__name__ = what + "s"
    return parse


def _names(reference: str) -> list[str]:
    import importlib

    module, _, function = reference.partition(":")
    return list(getattr(importlib.import_module(module), function)())


_KEY_CHUNK = re.compile(r"[^/*$#?\s]+")


def bus_name(text: str) -> str:
    """A name that is one chunk of a key expression (`targets/NAME/pose`): no / * $ # ?
    or spaces, not empty."""
    if not _KEY_CHUNK.fullmatch(text):
        raise argparse.ArgumentTypeError(
            f"must be a name without / * $ # ? or spaces (one chunk of a bus key), got {text!r}"
        )
    return text
