"""Names of models, datasets and aliases: one key segment and one file name, never a path."""

from __future__ import annotations

import re

NAME_PATTERN = r"^[a-z0-9][a-z0-9._-]{0,63}$"
_NAME = re.compile(NAME_PATTERN)
# An alias must not look like a version number, nor take the words the bus reserves.
RESERVED_ALIASES = ("latest", "events")


def check_name(value: str, what: str = "name") -> str:
    """The name unchanged, or ValueError saying what is wrong with it."""
    if not _NAME.fullmatch(value):
        raise ValueError(f"{what} {value[:80]!r} must match [a-z0-9][a-z0-9._-]{{0,63}}")
    return value


def check_alias(value: str) -> str:
    check_name(value, "alias")
    if value.isdigit() or value in RESERVED_ALIASES:
        raise ValueError(f"alias {value!r} is reserved (a version number, 'latest' or 'events')")
    return value
