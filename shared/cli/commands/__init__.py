"""The `attractor` subcommands, as data: each command and the module here that registers
it. The parser imports these modules; `attractor up` and `attractor demo` read the names
to start only services this build has."""

from __future__ import annotations

COMMANDS: dict[str, str] = {
    "fit": "learning",
    "rollout": "learning",
    "plot": "learning",
    "examples": "learning",
    "dmp-fit": "dmp",
    "bench": "bench",
    "bus": "bus",
    "record": "bus",
    "recorder": "bus",
    "replay": "bus",
    "inspect": "bus",
    "robots": "robots",
    "simulator": "sim",
    "tracker": "sim",
    "teach": "teach",
    "demos-from-log": "teach",
    "controller": "controller",
    "trainer": "trainer",
    "viewer": "viewer",
    "alive": "launch",
    "up": "launch",
    "demo": "launch",
    "docs": "docs",
}


def command_names() -> set[str]:
    """Every subcommand of this build (the launcher starts only services that exist)."""
    return set(COMMANDS)


def command_modules() -> list[str]:
    """The modules that register the commands, each once, in the table's order."""
    return list(dict.fromkeys(COMMANDS.values()))
