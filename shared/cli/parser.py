"""The argument parser every `attractor` command uses (subparsers inherit its class).

What differs from argparse's own:
- every flag reads its variable: `--max-speed` is also `ATTRACTOR_MAX_SPEED` (see below);
- every flag's help ends with its variable and its default, `(ATTRACTOR_RATE; 50)`,
  written here (`Formatter`): no help text types it;
- an error is one line, `attractor rollout: error: argument --dt: must be ... (see --help)`,
  exit 2, instead of the usage block;
- a flag that takes one value accepts a negative number or vector after a space:
  `--start -5,3` is read as `--start=-5,3` (argparse alone takes `-5,3` for an option).

The variable of a flag, `ATTRACTOR_<FLAG>` (`env_name`: its first long option, upper case,
`-` as `_`), stands in for the flag's default when the parser parses, so no flag can
forget it:
- a flag given on the command line wins; a variable set to the empty string counts as
  not set (a compose file's `VAR=`);
- its text is read as the flag's value would be, by the flag's `type` and `choices`;
- an on/off flag (`store_true`, `argparse.BooleanOptionalAction`, any flag that takes no
  value) reads it with `values.on_off` (1/true/yes/on, 0/false/no/off): on is the flag
  given, off is its default (`--no-batch` for `--batch/--no-batch`);
- a flag that takes several values (`action="append"`, `nargs="+"`/`"*"`/N) reads them
  comma-separated, each converted by its `type`: `ATTRACTOR_ROBOT=a,b` is
  `--robot a --robot b`; for `action="extend"` (a type that gives a list) the lists are
  joined, as on the command line;
- a required flag, or a required group of flags, is satisfied by a member's variable;
- a value the flag would refuse exits 2 with one line naming the variable, its value and
  the flag: `ATTRACTOR_RATE='0' (--rate): must be a finite number > 0, got '0'`.
`--help` (and `--version`, which no command has) reads no variable: nothing to set.

A flag whose default belongs to an options class (a dataclass or pydantic model) takes
None, "the owner's default", and states it in its help with
`Help(text, owner="module:Owner.field")`: the owner is imported only when the help is
shown, so building the parser stays fast. The handler passes `given(...)` (the flags not
None) to the owner, which applies its own defaults to the rest. A flag whose value is a
plain choice of the command keeps its `default=`, shown as it is.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import importlib
import inspect
import os
import re
import sys
from collections.abc import Iterator
from pathlib import PurePath
from typing import Any, NoReturn

from shared.switches import on_off

# A value, not an option: "-5", "-.5", "-5,3", "-1e3", "-inf" (refused later, by the type).
_NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)
_NO_VARIABLE = (argparse._HelpAction, argparse._VersionAction)
_SEVERAL = ("+", "*")


def env_name(flag: str) -> str:
    """`--max-speed` -> `ATTRACTOR_MAX_SPEED`."""
    return "ATTRACTOR_" + flag.lstrip("-").upper().replace("-", "_")


def flag_of(action: argparse.Action) -> str | None:
    """The long option whose variable the action reads, or None (a positional, --help)."""
    if isinstance(action, _NO_VARIABLE):
        return None
    return next((o for o in action.option_strings if o.startswith("--")), None)


class Help(str):
    """A flag's help text with the default its owner holds, shown as `(ATTRACTOR_X; 50)`.

    `default`: the value itself, what happens without the flag ("the model's own"), or
    a function of no arguments that works it out when the help is shown.
    `owner`: "module:Owner.field" (see `owner_default`), imported only when the help is
    shown: the default stays written once, in its owner, and building the parser stays fast.
    """

    default: object
    owner: str | None

    def __new__(cls, text: str, default: object = None, *, owner: str | None = None) -> Help:
        help_text = super().__new__(cls, text)
        help_text.default, help_text.owner = default, owner
        return help_text


def owner_default(reference: str) -> Any:
    """The default `"module:Owner.field"` names: the field's default in a dataclass or a
    pydantic model, the keyword's default of a function or a class's constructor, else
    the attribute of `Owner()` (a property such as `ControllerOptions.rate_hz`);
    `"module:CONSTANT"`: a module's constant."""
    module, _, path = reference.partition(":")
    *owner_path, name = path.split(".")
    owner: Any = importlib.import_module(module)
    if not owner_path:  # "module:CONSTANT"
        return getattr(owner, name)
    for part in owner_path:  # "module:Class.method.keyword" too
        owner = getattr(owner, part)
    if dataclasses.is_dataclass(owner):
        field = {f.name: f for f in dataclasses.fields(owner)}.get(name)
        if field is not None and field.default is not dataclasses.MISSING:
            return field.default
        if field is not None and field.default_factory is not dataclasses.MISSING:
            return field.default_factory()
    elif name in getattr(owner, "model_fields", {}):  # pydantic
        return owner.model_fields[name].get_default(call_default_factory=True)
    else:  # a function's keyword, or a class's __init__'s
        parameter = inspect.signature(owner).parameters.get(name)
        if parameter is not None and parameter.default is not inspect.Parameter.empty:
            return parameter.default
    return getattr(owner(), name)


def given(**values: Any) -> dict[str, Any]:
    """The flags given (not None): what a handler passes on, so that the owner of the
    others' defaults applies its own."""
    return {name: value for name, value in values.items() if value is not None}


def shown_default(action: argparse.Action) -> str:
    """The default a flag's help states ("" for none): its `Help`'s, else its own."""
    if isinstance(action.help, Help):
        help_text = action.help
        default = owner_default(help_text.owner) if help_text.owner else help_text.default
        if callable(default):  # worked out when the help is shown
            default = default()
    elif action.nargs == 0 and not isinstance(action, argparse.BooleanOptionalAction):
        return ""  # a switch is off unless given
    else:
        default = action.default
    return _format_value(default)


def _format_value(value: object) -> str:
    if value is None or value is argparse.SUPPRESS or value == []:
        return ""
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, PurePath):
        return str(value)
    if isinstance(value, (tuple, list)):
        return ",".join(_format_value(v) for v in value)
    return str(value)


class Formatter(argparse.HelpFormatter):
    """argparse's layout, each flag's help followed by `(ATTRACTOR_FLAG; default)`."""

    def _format_action(self, action: argparse.Action) -> str:
        flag = flag_of(action)
        if flag is not None:
            default = shown_default(action)
            suffix = env_name(flag) + (f"; {default}" if default else "")
            text = f"{action.help or ''} ({suffix.replace('%', '%%')})".strip()
            action = copy.copy(action)
            action.help = text
        return super()._format_action(action)


class _Unset:
    """In the namespace while parsing: the flag was not given (its variable applies)."""

    def __repr__(self) -> str:
        return "<not given>"


class Parser(argparse.ArgumentParser):
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_known_args(self, args=None, namespace=None):
        args = list(sys.argv[1:] if args is None else args)
        namespace = argparse.Namespace() if namespace is None else namespace
        from_env = dict(self._variables_set())
        groups = [
            group
            for group in self._mutually_exclusive_groups
            if any(action in from_env for action in group._group_actions)
        ]
        watched = list(dict.fromkeys([*from_env, *(a for g in groups for a in g._group_actions)]))
        # Marked "not given" while parsing. `append` copies the default it finds, so it keeps
        # its own: a given `append` flag holds a new list, and `is` tells them apart.
        unset = _Unset()
        for action in watched:
            if not self._appends(action) and not hasattr(namespace, action.dest):
                setattr(namespace, action.dest, unset)
        relaxed = [a for a in from_env if a.required] + [g for g in groups if g.required]
        for item in relaxed:  # a variable satisfies a required flag or group
            item.required = False
        try:
            namespace, extras = super().parse_known_args(
                self._join_negative_values(args), namespace
            )
        finally:
            for item in relaxed:
                item.required = True
        on_the_line = set()
        for action in watched:
            current = getattr(namespace, action.dest, None)
            if current is unset:
                self._set_default(action, namespace)
            elif not (self._appends(action) and current is action.default):
                on_the_line.add(action)
        # In a group of flags that exclude each other, one given sets the others' variables
        # aside (`--paths P` with ATTRACTOR_TASK set is --paths P).
        aside = {a for g in groups if on_the_line & set(g._group_actions) for a in g._group_actions}
        for action, (variable, text) in from_env.items():
            if action not in on_the_line and action not in aside:
                self._apply_variable(action, variable, text, namespace)
        return namespace, extras

    def _variables_set(self) -> Iterator[tuple[argparse.Action, tuple[str, str]]]:
        """(flag, (its variable, the variable's text)) for each variable set, not empty."""
        for action in self._actions:
            flag = flag_of(action)
            variable = env_name(flag) if flag else ""
            text = os.environ.get(variable, "") if flag else ""
            if text != "":
                yield action, (variable, text)

    @staticmethod
    def _appends(action: argparse.Action) -> bool:
        return isinstance(action, (argparse._AppendAction, argparse._ExtendAction))

    def _set_default(self, action: argparse.Action, namespace: argparse.Namespace) -> None:
        """What argparse leaves for a flag not given (a string default converted)."""
        if action.default is argparse.SUPPRESS:
            if hasattr(namespace, action.dest):
                delattr(namespace, action.dest)
        elif isinstance(action.default, str):
            setattr(namespace, action.dest, self._get_value(action, action.default))
        else:
            setattr(namespace, action.dest, action.default)

    def _apply_variable(self, action, variable: str, text: str, namespace) -> None:
        """The variable's text as the flag's value (see the module's docstring)."""
        flag = flag_of(action)
        try:
            if action.nargs == 0:  # on/off: on is the flag given
                try:
                    on = on_off(text)
                except ValueError as error:
                    raise argparse.ArgumentError(action, str(error)) from None
                if isinstance(action, argparse.BooleanOptionalAction):
                    action(self, namespace, [], flag if on else f"--no-{flag[2:]}")
                elif on:
                    action(self, namespace, [], flag)
                return
            if self._appends(action) or action.nargs in _SEVERAL or isinstance(action.nargs, int):
                value: Any = [self._checked(action, item.strip()) for item in text.split(",")]
                if isinstance(action, argparse._ExtendAction):  # each item's type gives a list
                    value = [one for item in value for one in item]
                if self._appends(action):
                    value = list(action.default or []) + value
            else:
                value = self._checked(action, text)
        except argparse.ArgumentError as error:
            self.error(f"{variable}={text!r} ({flag}): {error.message}")
        setattr(namespace, action.dest, value)

    def _checked(self, action: argparse.Action, text: str) -> Any:
        value = self._get_value(action, text)
        self._check_value(action, value)
        return value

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
