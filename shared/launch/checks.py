"""What `attractor up` and `attractor demo` check before they start any process.

A service that refuses its input once started would leave the others running and end the
launcher with exit 1; so the launcher asks, first, what each service would refuse: its
command line as that service's own parser reads it (with the ATTRACTOR_* variables it
inherits), the recording, the trainer's folder and its port.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Iterable
from pathlib import Path

from shared.cli.network import check_port_free, parse_endpoint, port_problem
from shared.cli.paths import UsageError, check_files, check_folder
from shared.launch.services import ServiceSpec, StackOptions


def check_stack(options: StackOptions, specs: Iterable[ServiceSpec]) -> None:
    """UsageError, naming the launcher's flag, for what the services in `specs` would
    refuse at start; nothing is started or written."""
    specs = list(specs)
    commands = {spec.command for spec in specs}
    check_command_lines(specs)
    if "recorder" in commands and options.record is not None:
        check_new_recording(options.record)
    if "trainer" in commands:
        check_folder("--data-dir", options.data_dir)
        check_trainer_port(options)  # last: the only check that depends on other processes


def check_scenario(flag: str, text: str) -> None:
    """A tracker scenario: a kind, or a file that reads and validates (ValueError)."""
    from shared.targets.loading import load_scenario, scenario_file, scenario_from_options

    path = scenario_file(text)
    if path is None:
        scenario_from_options(text, {})  # a misspelt kind: the message lists the kinds
    else:
        load_scenario(check_files({flag: path})[flag])


def check_new_recording(path: Path) -> None:
    """`--record`: a file that can be written and is not there yet (the recorder keeps an
    existing recording, and the launcher has no --force to pass on)."""
    check_files(outputs={"--record": path})  # a folder, a pipe, a folder not writable
    if path.exists():
        raise UsageError(f"--record {path}: exists; the recorder keeps it, name a new file")


def check_trainer_port(options: StackOptions) -> None:
    """The trainer's port must be free, unless a stack is running already (its hub is
    listening): a running trainer is then used instead of a new one."""
    hub = parse_endpoint(options.hub, any_port=False)
    if port_problem(hub.host, hub.port) is not None:  # a hub is up: its trainer may be too
        return
    where = f"--trainer-host {options.trainer_host} --trainer-port {options.trainer_port}"
    check_port_free(where, options.trainer_host, options.trainer_port)


def check_command_lines(specs: Iterable[ServiceSpec]) -> None:
    """Each spec's `attractor COMMAND ARGS` parsed as the service would parse it."""
    from shared.cli.main import build_parser  # the whole CLI: the commands' own parsers

    parser = build_parser()
    for spec in specs:
        said = io.StringIO()
        try:
            with contextlib.redirect_stderr(said):  # the parser's one line, reworded below
                parser.parse_args([spec.command, *spec.args])
        except SystemExit:
            reason = said.getvalue().strip().partition("error: ")[2] or said.getvalue().strip()
            raise UsageError(f"the {spec.name} it would start refuses: {reason}") from None
