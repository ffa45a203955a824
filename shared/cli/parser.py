"""The argument parser every `attractor` command uses (subparsers inherit its class).

Two things differ from argparse's own:
- an error is one line, `attractor rollout: error: argument --dt: must be ... (see --help)`,
  exit 2, instead of the usage block;
- a flag that takes one value accepts a negative number or vector after a space:
  `--start -5,3` is read as `--start=-5,3` (argparse alone takes `-5,3` for an option).
`Switch` is an on/off flag that also reads `ATTRACTOR_<FLAG>` (1/true/yes/on, 0/false/no/off).
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from typing import NoReturn

from shared.bus.options import env_default
from shared.cli.values import switch_value

# A value, not an option: "-5", "-.5", "-5,3", "-1e3", "-inf" (refused later, by the type).
_NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_known_args(self, args=None, namespace=None):
        args = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(self._join_negative_values(args), namespace)

    def _join_negative_values(self, args: list[str]) -> list[str]:
        """`--flag -5,3` as `--flag=-5,3` for this parser's flags that take one value."""
        takes_value = {
            option: action
            for action in self._actions
            for option in action.option_strings
            if action.nargs is None and option.startswith("--")
        }
        out: list[str] = []
        i = 0
        while i < len(args):
            token = args[i]
            if token == "--":
                return out + args[i:]
            following = args[i + 1] if i + 1 < len(args) else None
            option = self._value_option(token, takes_value)
            if option and following is not None and _NEGATIVE_VALUE.match(following):
                out.append(f"{token}={following}")
                i += 2
                continue
            out.append(token)
            i += 1
        return out

    def _value_option(self, token: str, takes_value: dict) -> bool:
        if not token.startswith("--") or "=" in token:
            return False
        if token in takes_value:
            return True
        if not self.allow_abbrev:
            return False
        # An abbreviation argparse would accept: a unique prefix of one long option.
        matches = {
            action
            for action in self._actions
            for option in action.option_strings
            if option.startswith(token)
        }
        return len(matches) == 1 and next(iter(matches)) in takes_value.values()


class Switch(argparse.Action):
    """`--max`: True when given; otherwise `ATTRACTOR_MAX` when set, else False."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kw):
        # argparse converts a string default (the environment's) with `type`, or says why not.
        default = env_default(option_strings[0], False)
        super().__init__(option_strings, dest, nargs=0, default=default, type=switch_value, **kw)

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        setattr(namespace, self.dest, True)


class OnOff(argparse.BooleanOptionalAction):
    """`--batch` / `--no-batch`: as given; otherwise `ATTRACTOR_BATCH` when set (read as
    `Switch` reads it), else `default`."""

    def __init__(self, option_strings: Sequence[str], dest: str, default: bool = False, **kw):
        default = env_default(option_strings[0], default)
        super().__init__(option_strings, dest, default=default, type=switch_value, **kw)
