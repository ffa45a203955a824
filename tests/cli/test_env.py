"""Every optional flag of every command reads its ATTRACTOR_<FLAG> variable, one way.

The rule lives in `shared.cli.parser.Parser` (every command's parser and subparser): these
tests walk the parser `attractor` builds, so a flag added anywhere is checked here. For
each flag the variable must give what the flag gives on the command line; a bad on/off
variable exits 2 with one line naming it; each help states the default its owner holds.
"""

from __future__ import annotations

import argparse
import os

import pytest

from shared.cli.main import build_parser
from shared.cli.parser import Help, env_name, flag_of, owner_default, shown_default

PARSER = build_parser()
# Values a flag may take, tried in order until one parses on the command line and differs
# from the flag's default (choices come first: a choice that is not the default).
CANDIDATES = (
    *("3", "0.5", "DEBUG", "1,2,3", "320x240", "tcp/127.0.0.1:7000", "x"),
    *("katana", "katana_brick", "viewer", "dask://127.0.0.1:8786", "12"),  # names, in range
)
# Required flags the command line gives when they are not the flag under test.
REQUIRED = {"--start": "1,1", "--dt": "0.1", "--steps": "5", "--out": "out.x", "--robot": "katana"}


def commands(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()):
    """(path, parser) of every command that runs: `("bench", "lasa")`, `("fit",)`, ..."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from commands(sub, (*path, name))
            return
    yield path, parser


FLAGS = [
    (path, parser, action)
    for path, parser in commands(PARSER)
    for action in parser._actions
    if flag_of(action)
]
IDS = [f"{' '.join(path)} {flag_of(action)}" for path, _, action in FLAGS]
SWITCHES = [(p, a) for p, _, a in FLAGS if a.nargs == 0]


@pytest.fixture(autouse=True)
def clean_env(monkeypatch):
    for name in list(os.environ):
        if name.startswith("ATTRACTOR_"):
            monkeypatch.delenv(name)


def required_argv(parser: argparse.ArgumentParser, tested: argparse.Action) -> list[str]:
    """The positionals and required flags, except the flag under test (its variable must
    stand in for it) and a required group it belongs to."""
    argv = []
    for action in parser._actions:
        if action is tested or (action.option_strings and flag_of(action) is None):
            continue  # the flag under test, --help
        if not action.option_strings and action.nargs not in ("*", "?"):
            argv.append("x")
        elif action.option_strings and action.required:
            argv += [flag_of(action), REQUIRED[flag_of(action)]]
    for group in parser._mutually_exclusive_groups:
        if group.required and tested not in group._group_actions:
            argv += [flag_of(group._group_actions[0]), "x"]
    return argv


def parse(path, argv) -> argparse.Namespace:
    return PARSER.parse_args([*path, *argv])


def a_value(path, argv, action) -> str:
    """A text the flag takes on the command line, giving other than its default."""
    try:
        default = getattr(parse(path, argv), action.dest, None)
    except SystemExit:  # a required flag, or a member of a required group
        default = None
    texts = [str(c) for c in action.choices or () if c != default] + list(CANDIDATES)
    for text in texts:
        try:
            got = getattr(parse(path, [*argv, f"{flag_of(action)}={text}"]), action.dest)
        except SystemExit:
            continue
        if got != default:
            return text
    raise AssertionError(f"no candidate value for {flag_of(action)}")


@pytest.mark.parametrize(("path", "parser", "action"), FLAGS, ids=IDS)
def test_each_flag_is_settable_through_its_variable(path, parser, action, monkeypatch, capsys):
    flag, variable = flag_of(action), env_name(flag_of(action))
    argv = required_argv(parser, action)
    if action.nargs == 0:  # on/off: on is the flag given; off its default (or --no-FLAG)
        monkeypatch.setenv(variable, "on")
        assert vars(parse(path, argv)) == vars(parse(path, [*argv, flag]))
        off = [f"--no-{flag[2:]}"] if isinstance(action, argparse.BooleanOptionalAction) else []
        monkeypatch.setenv(variable, "off")
        assert vars(parse(path, argv)) == vars(parse(path, [*argv, *off]))
        return
    if (path, flag) == (("controller",), "--robot"):  # entries, as --robot a --robot b
        from services.controller.main import robot_entries

        monkeypatch.setenv(variable, "katana,hoap3")
        from_env = parse(path, argv)
        assert from_env.robot == "katana,hoap3"
        given = parse(path, [*argv, "--robot", "katana", "--robot", "hoap3"])
        assert robot_entries(from_env) == robot_entries(given)
        return
    text = a_value(path, argv, action)
    monkeypatch.setenv(variable, text)
    from_env = parse(path, argv)
    monkeypatch.delenv(variable)
    given = parse(path, [*argv, f"{flag}={text}"])
    assert getattr(from_env, action.dest) == getattr(given, action.dest)


@pytest.mark.parametrize(
    ("path", "action"), SWITCHES, ids=[f"{' '.join(p)} {flag_of(a)}" for p, a in SWITCHES]
)
def test_a_bad_on_off_variable_exits_2_with_one_line_naming_it(path, action, monkeypatch, capsys):
    variable = env_name(flag_of(action))
    monkeypatch.setenv(variable, "perhaps")
    parser = dict(commands(PARSER))[path]
    with pytest.raises(SystemExit) as done:
        parse(path, required_argv(parser, action))
    assert done.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"{variable}='perhaps'" in lines[0], lines


@pytest.mark.parametrize("text", ["1", "TRUE", " yes ", "On"])
def test_on_reads_in_any_case(text, monkeypatch):
    monkeypatch.setenv("ATTRACTOR_QUIET", text)
    assert parse(("examples",), []).quiet is True


@pytest.mark.parametrize("text", ["0", "False", "NO", "off"])
def test_off_reads_in_any_case(text, monkeypatch):
    monkeypatch.setenv("ATTRACTOR_BATCH", text)
    assert parse(("controller",), []).batch is False


def test_a_repeatable_flag_reads_its_variable_comma_separated(monkeypatch):
    monkeypatch.setenv("ATTRACTOR_ROBOT", "katana,hoap3")
    assert parse(("simulator",), []).robot == ["katana", "hoap3"]
    assert parse(("simulator",), ["--robot", "icub"]).robot == ["icub"]  # the line wins
    monkeypatch.setenv("ATTRACTOR_FIT_OPTION", "a=1,b=2")
    assert parse(("bench", "lasa"), []).fit_option == ["a=1", "b=2"]


def test_the_command_line_wins_over_the_variable(monkeypatch):
    monkeypatch.setenv("ATTRACTOR_RATE", "20")
    monkeypatch.setenv("ATTRACTOR_BATCH", "off")
    args = parse(("controller",), ["--rate", "30", "--batch"])
    assert args.rate == 30.0 and args.batch is True
    monkeypatch.setenv("ATTRACTOR_TIMEOUT", "x")  # refused only when it is used
    assert parse(("alive",), ["--timeout", "1"]).timeout == 1.0


def test_an_empty_variable_is_not_set(monkeypatch):
    monkeypatch.setenv("ATTRACTOR_RATE", "")
    monkeypatch.setenv("ATTRACTOR_LOCKSTEP", "")
    args = parse(("controller",), [])
    assert args.rate is None and args.lockstep is False


def test_a_variable_the_flag_refuses_names_variable_value_and_flag(monkeypatch, capsys):
    monkeypatch.setenv("ATTRACTOR_POLICY", "lqr")
    with pytest.raises(SystemExit) as done:
        parse(("controller",), [])
    assert done.value.code == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "ATTRACTOR_POLICY='lqr' (--policy): invalid choice" in line


def test_a_variable_satisfies_a_required_flag_and_a_required_group(monkeypatch):
    monkeypatch.setenv("ATTRACTOR_OUT", "m.json")
    assert parse(("fit",), ["demos.csv"]).out == "m.json"
    monkeypatch.setenv("ATTRACTOR_TASK", "katana_brick")
    args = parse(("teach",), [])
    assert args.task == "katana_brick" and args.paths is None
    # In a group of flags that exclude each other, one given sets the others' variables aside.
    args = parse(("teach",), ["--paths", "p.csv"])
    assert args.paths == "p.csv" and args.task is None


def test_the_hub_fallback_reads_on_off_and_refuses_junk():
    from shared.bus.settings import BusSettings

    assert BusSettings.from_env({"ATTRACTOR_HUB_FALLBACK": "on"}).hub_fallback is True
    assert BusSettings.from_env({"ATTRACTOR_HUB_FALLBACK": "OFF"}).hub_fallback is False
    with pytest.raises(ValueError, match="ATTRACTOR_HUB_FALLBACK='maybe'"):
        BusSettings.from_env({"ATTRACTOR_HUB_FALLBACK": "maybe"})


@pytest.mark.parametrize("variable", ["ATTRACTOR_HUB_FALLBACK", "ATTRACTOR_DEBUG"])
def test_a_bad_on_off_variable_of_the_bus_or_cli_exits_2_through_a_command(
    variable, monkeypatch, capsys, tmp_path
):
    from shared.cli.main import main

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv(variable, "maybe")
    assert main(["alive", "--timeout", "0.1"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("error:") and f"{variable}='maybe'" in line


# ---- the help states the default its owner holds --------------------------------------


def help_text(path) -> str:
    """The command's help, its lines joined (argparse wraps them)."""
    return " ".join(dict(commands(PARSER))[path].format_help().split())


def _owner(module: str, name: str):
    import importlib

    return getattr(importlib.import_module(module), name)


def _keyword(module: str, function: str, name: str):
    import inspect

    return inspect.signature(_owner(module, function)).parameters[name].default


OWNED = [
    (("controller",), "--rate", lambda: _owner("shared.control", "ControllerOptions")().rate_hz),
    (
        ("controller",),
        "--max-speed",
        lambda: _owner("shared.control", "ControllerOptions").max_speed,
    ),
    (
        ("controller",),
        "--tolerance",
        lambda: _owner("shared.control", "ControllerOptions").tolerance,
    ),
    (
        ("up",),
        "--trainer-port",
        lambda: _owner("shared.launch.services", "StackOptions").trainer_port,
    ),
    (("up",), "--data-dir", lambda: _owner("shared.launch.services", "StackOptions").data_dir),
    (("up",), "--robot", lambda: _owner("shared.launch.services", "StackOptions").robot),
    (("demo",), "--shift-after", lambda: _owner("shared.launch.demo", "DemoOptions").shift_after_s),
    (("fit",), "--k-max", lambda: _owner("shared.ds", "FitOptions")().k_max),
    (("fit",), "--mesh", lambda: _owner("shared.ds.options", "RegionOptions")().mesh_per_dim),
    (("simulator",), "--rate", lambda: _owner("shared.sim.schedule", "StepSchedule")().rate_hz),
    (
        ("trainer",),
        "--max-upload-mb",
        lambda: _owner("services.trainer.app", "TrainerSettings")().max_upload_mb,
    ),
    (("replay",), "--settle", lambda: _keyword("shared.bus.replay", "replay", "settle_s")),
    (("teach",), "--timeout", lambda: _keyword("shared.teach.session", "teach", "timeout_s")),
]


@pytest.mark.parametrize(("path", "flag", "owner"), OWNED, ids=[f"{p[0]} {f}" for p, f, _ in OWNED])
def test_the_help_states_the_owners_default(path, flag, owner):
    value = owner()
    shown = f"{value:g}" if isinstance(value, float) else str(value)
    assert f"{flag} " in help_text(path)
    assert f"({env_name(flag)}; {shown})" in help_text(path)


@pytest.mark.parametrize(("path", "parser", "action"), FLAGS, ids=IDS)
def test_each_help_names_its_variable_once_and_its_owner_resolves(path, parser, action):
    shown_default(action)  # an owner that moved or was renamed fails here
    assert "ATTRACTOR_" not in str(action.help or ""), "the formatter writes the variable"
    if isinstance(action.help, Help) and action.help.owner:
        assert owner_default(action.help.owner) is not None


def test_flags_with_an_owner_take_none():
    for _, _, action in FLAGS:
        if isinstance(action.help, Help) and action.help.owner:
            assert action.default is None, flag_of(action)


def test_the_launchers_children_see_its_variables_but_not_its_json():
    from shared.bus.settings import BusSettings
    from shared.launch.environment import child_env

    base = {"ATTRACTOR_JSON": "summary.json", "ATTRACTOR_LOG_LEVEL": "DEBUG", "PATH": "/bin"}
    env = child_env(BusSettings(), base)
    assert "ATTRACTOR_JSON" not in env
    assert env["ATTRACTOR_LOG_LEVEL"] == "DEBUG" and env["PATH"] == "/bin"


def test_the_demo_records_under_the_robot_it_runs_when_no_robot_is_given(monkeypatch):
    from shared.cli.commands.launch import default_recording, stack_options
    from shared.cli.main import build_parser

    for name in [n for n in __import__("os").environ if n.startswith("ATTRACTOR_")]:
        monkeypatch.delenv(name)
    from shared.bus.settings import BusSettings

    stack = stack_options(build_parser().parse_args(["demo", "--headless"]), BusSettings())
    assert stack.robot == "katana"  # StackOptions' default
    assert default_recording(stack.robot).name.startswith("demo-katana-")


def test_a_child_listens_where_its_bus_settings_say_on_another_host():
    from shared.bus.settings import BusSettings
    from shared.launch.environment import child_env

    here = child_env(BusSettings(), {"PATH": "/bin"})
    assert "ATTRACTOR_ZENOH_LISTEN" not in here and "ATTRACTOR_ZENOH_MODE" not in here
    there = BusSettings(connect=["tcp/10.1.2.1:7447"], listen=["tcp/10.1.2.3:0"], mode="client")
    env = child_env(there, {"PATH": "/bin"}, isolated=True)
    assert env["ATTRACTOR_ZENOH_CONNECT"] == "tcp/10.1.2.1:7447"
    assert env["ATTRACTOR_ZENOH_LISTEN"] == "tcp/10.1.2.3:0"
    assert env["ATTRACTOR_ZENOH_MODE"] == "client"
    assert BusSettings.from_env(env).listen == ["tcp/10.1.2.3:0"]
