"""compose.yaml agrees with the CLI and the launcher: services, commands, ATTRACTOR_* keys."""

from __future__ import annotations

import argparse

import pytest
import yaml

from shared.bus.settings import BusSettings
from shared.cli.main import build_parser
from shared.cli.parser import env_name
from shared.launch.environment import REPO
from shared.launch.services import StackOptions, stack_services

COMPOSE = yaml.safe_load((REPO / "compose.yaml").read_text())
SERVICES = {n: s for n, s in COMPOSE["services"].items() if n != "zenoh"}


def _subparser(command: str) -> argparse.ArgumentParser:
    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert command in action.choices, f"no `attractor {command}`"
    return action.choices[command]


def _env_keys(parser: argparse.ArgumentParser) -> set[str]:
    return {env_name(o) for a in parser._actions for o in a.option_strings if o.startswith("--")}


def test_compose_runs_the_launchers_services_and_a_zenoh_router():
    launched = {s.name for s in stack_services(StackOptions())} - {"bus"}
    assert set(SERVICES) == launched
    assert COMPOSE["services"]["zenoh"]["image"].startswith("eclipse/zenoh:")
    assert {"trainer-data", "recordings"} <= set(COMPOSE["volumes"])
    # The controller follows the model `attractor demo` trains, as under `attractor up`.
    model = SERVICES["controller"]["environment"]["ATTRACTOR_MODEL"]
    assert model == f"{StackOptions().model_name}@production"


@pytest.mark.parametrize("name", sorted(SERVICES))
def test_each_service_command_and_environment_exist_in_the_cli(name):
    service = SERVICES[name]
    command = service["command"]
    assert command[0] == name
    build_parser().parse_args(command)  # an unknown command or flag exits here
    flags = _env_keys(_subparser(name))
    for key, value in service["environment"].items():
        assert key.startswith("ATTRACTOR_"), key
        if key in flags:
            continue
        # The rest must be bus settings the environment alone configures.
        assert BusSettings.from_env({key: str(value)}) != BusSettings(), f"{name}: {key}"


@pytest.mark.parametrize("name", sorted(SERVICES))
def test_each_health_check_is_a_real_command(name):
    test = SERVICES[name]["healthcheck"]["test"]
    assert test[0] == "CMD"
    if test[1] == "attractor":
        args = build_parser().parse_args(test[2:])
        assert args.command == "alive" and args.here
        assert args.services in ([], [name])
    else:
        assert "/readyz" in " ".join(test) and name == "trainer"
