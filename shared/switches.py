"""The one reading of an on/off value, for the command line and for the environment
variables read below it (the bus settings): a low module that every room may import."""

from __future__ import annotations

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
