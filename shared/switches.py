"""The one reading of an on/off value, for the command line and for the environment
variables read below it (the bus settings): a low module that every room may import."""

from __future__ import annotations

import os

ON = ("1", "true", "yes", "on")
OFF = ("0", "false", "no", "off")


def on_off(text: str) -> bool:
    """The one reading of an on/off value, wherever it comes from (`ATTRACTOR_MAX=1`,
    `ATTRACTOR_HUB_FALLBACK=off`): 1/true/yes/on or 0/false/no/off, any case and spaces
    around; anything else is a ValueError naming the text."""
    lowered = text.strip().lower()
    if lowered in ON:
        return True
    if lowered in OFF:
        return False
    raise ValueError(f"must be {'/'.join(ON)} or {'/'.join(OFF)}, got {text!r}")


def debugging() -> bool:
    """ATTRACTOR_DEBUG, on or off (not set or empty: off): whether an unexpected error shows
    its traceback; ValueError naming the variable otherwise."""
    text = os.environ.get("ATTRACTOR_DEBUG", "")
    try:
        return text != "" and on_off(text)
    except ValueError as error:
        raise ValueError(f"ATTRACTOR_DEBUG={text!r}: {error}") from None
