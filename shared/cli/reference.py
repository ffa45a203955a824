"""The command line as data: every command path of a parser, with its arguments.

`commands(parser)` lists each command and subcommand (`("bench", "lasa")`) with its help,
usage and arguments, in the parser's order; `render(parser)` is the Markdown reference that
`attractor docs` writes as docs/cli-reference.md; the docs' tests use `find` and `flags` to
check every `attractor ...` command line the documentation shows.

Build the parser inside `clean_environment()`: defaults read `ATTRACTOR_<FLAG>` when the
parser is built, and usage lines wrap at the terminal's width.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

from shared.cli.parser import env_name, shown_default

USAGE_COLUMNS = "100"  # argparse wraps usage lines at $COLUMNS - 2


@dataclass(frozen=True)
class Argument:
    """One flag (`names` its option strings) or positional (`names` its metavar)."""

    names: tuple[str, ...]
    metavar: str | None  # the value's name, None for an on/off flag
    help: str
    default: object
    positional: bool

    @property
    def variable(self) -> str | None:
        """The environment variable a flag is also read from, by the rule `ATTRACTOR_<FLAG>`."""
        return None if self.positional else env_name(self.names[0])


@dataclass(frozen=True)
class Command:
    path: tuple[str, ...]  # () is `attractor` itself
    help: str
    usage: str
    arguments: tuple[Argument, ...]
    subcommands: tuple[str, ...]

    @property
    def name(self) -> str:
        return " ".join(("attractor", *self.path))


@contextmanager
def clean_environment() -> Iterator[None]:
    """No `ATTRACTOR_*` variable and a fixed width while the block runs: the parser's
    defaults and usage lines as a fresh shell gives them."""
    saved = {k: v for k, v in os.environ.items() if k.startswith("ATTRACTOR_") or k == "COLUMNS"}
    for key in saved:
        del os.environ[key]
    os.environ["COLUMNS"] = USAGE_COLUMNS
    try:
        yield
    finally:
        os.environ.pop("COLUMNS", None)
        os.environ.update(saved)


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The parser's subcommands by name ({} for a leaf)."""
    found: dict[str, argparse.ArgumentParser] = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            found.update(action.choices)
    return found


def find(parser: argparse.ArgumentParser, path: Sequence[str]) -> argparse.ArgumentParser | None:
    """The parser of `attractor PATH...`, or None when a name on the way is not a command."""
    for name in path:
        parser = subcommands(parser).get(name)
        if parser is None:
            return None
    return parser


def flags(parser: argparse.ArgumentParser) -> set[str]:
    """Every option string the parser (not its subcommands) accepts, `-h` and `--help` too."""
    return {option for action in parser._actions for option in action.option_strings}


def commands(parser: argparse.ArgumentParser) -> list[Command]:
    """Every command of `parser`, depth first in the parser's order, itself first."""
    return list(_walk(parser, (), parser.description or ""))


def _walk(parser: argparse.ArgumentParser, path: tuple[str, ...], help: str) -> Iterator[Command]:
    helps: dict[str, str] = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps.update({choice.dest: choice.help or "" for choice in action._choices_actions})
    children = subcommands(parser)
    yield Command(
        path=path,
        help=help,
        usage=parser.format_usage().removeprefix("usage: ").rstrip(),
        arguments=tuple(_arguments(parser)),
        subcommands=tuple(children),
    )
    for name, child in children.items():
        yield from _walk(child, (*path, name), helps.get(name, ""))


def _arguments(parser: argparse.ArgumentParser) -> Iterator[Argument]:
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction | argparse._SubParsersAction):
            continue
        positional = not action.option_strings
        if action.nargs == 0:
            metavar = None
        elif action.metavar is not None:
            metavar = (
                action.metavar if isinstance(action.metavar, str) else " ".join(action.metavar)
            )
        elif action.choices is not None:
            metavar = "{" + ",".join(str(c) for c in action.choices) + "}"
        else:
            metavar = action.dest if positional else action.dest.upper()
        yield Argument(
            names=(metavar or action.dest,) if positional else tuple(action.option_strings),
            metavar=metavar,
            help=" ".join((action.help or "").split()),
            default=None if positional else shown_default(action),
            positional=positional,
        )


# -- the Markdown page ------------------------------------------------------------------


def render(parser: argparse.ArgumentParser, header: str) -> str:
    """docs/cli-reference.md: `header` (the generated-file line), then every command."""
    found = commands(parser)
    lines = [
        header,
        "",
        "# Command-line reference",
        "",
        "Every `attractor` command and subcommand with every argument, read from the parser "
        "itself (what `attractor COMMAND --help` prints). The conventions (exit codes, "
        "one-line errors, files, `--json`) are in [cli.md](cli.md).",
        "",
        "The rule: every flag can also be set as the environment variable beside it, "
        "`ATTRACTOR_<FLAG>` (`--data-dir` is `ATTRACTOR_DATA_DIR`); a flag given on the "
        "command line wins. On/off flags take 1/true/yes/on or 0/false/no/off. A default is "
        "what the parser holds with no such variable set; a dash means it holds none, and the "
        "help says what applies then.",
        "",
        "| command | what it does |",
        "|---|---|",
    ]
    for command in found[1:]:
        lines.append(f"| [`{command.name}`](#{_anchor(command.name)}) | {_cell(command.help)} |")
    for command in found[1:]:
        lines += ["", f"{'#' * min(len(command.path) + 1, 4)} {command.name}", ""]
        if command.help:
            lines += [_sentence(command.help), ""]
        lines += ["```", command.usage, "```"]
        if command.subcommands:
            names = ", ".join(f"`{name}`" for name in command.subcommands)
            lines += ["", f"Subcommands: {names}."]
        if command.arguments:
            lines += ["", "| argument | variable | default | help |", "|---|---|---|---|"]
            for a in command.arguments:
                lines.append(
                    f"| {_invocation(a)} | {f'`{a.variable}`' if a.variable else ''} | "
                    f"{'' if a.positional else _default(a)} | {_cell(a.help)} |"
                )
    return "\n".join(lines) + "\n"


def _invocation(argument: Argument) -> str:
    if argument.positional:
        return f"`{argument.names[0]}`"
    value = f" {argument.metavar}" if argument.metavar else ""
    return ", ".join(f"`{name}{value}`" for name in argument.names).replace("|", "\\|")


def _default(argument: Argument) -> str:
    value = argument.default  # as the help states it (the owner's default)
    if argument.metavar is None and value in ("", None):  # a switch: off unless given
        return "off"
    if value is None or value == "" or value == []:
        return "-"
    return _cell(f"`{value}`")


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _sentence(text: str) -> str:
    text = " ".join(text.split())
    return text[:1].upper() + text[1:] + ("" if text.endswith(".") else ".")


def _anchor(heading: str) -> str:
    """GitHub's anchor of a heading of plain words: lower case, spaces as hyphens."""
    return heading.lower().replace(" ", "-")
