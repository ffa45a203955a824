"""Bad input to the services and the workflow commands, one table per command: exit 2, one
line on stderr naming the problem, no file created, changed or removed, and no process
left behind (this process has the same children after as before: no Meshcat server, no
service `up` or `demo` started).

Each row runs `shared.cli.main.main(argv)` in-process, on a bus endpoint of its own that
no hub listens on: every row is refused before a session, a port or a process is opened.
A service row also gives `--duration`, so that a check that went missing fails the row at
once instead of running the service until the suite's timeout. `{busy}` in a row is a
port a real process listens on (`busy_port`, killed by pid at the end).
"""

from __future__ import annotations

import shlex
import signal
import subprocess
import sys
from collections.abc import Iterator

import psutil
import pytest

from shared.cli.main import main
from shared.launch.environment import REPO, child_env
from shared.launch.ports import free_endpoint
from tests.cli.test_bad_input import fifo, folder, make_files, snapshot

NAN_SCENE = (
    '{"objects": [{"name": "b", "shape": "sphere", "size": [0.02], "position": [NaN, 0, 0]}]}'
)
INF_SIZE_SCENE = "objects:\n  - {name: b, shape: sphere, size: [.inf], position: [0, 0, 0]}\n"
TEXT_SCENE = (
    '{"objects": [{"name": "b", "shape": "sphere", "size": [0.02], "position": ["a", 0, 0]}]}'
)
NAN_SCENARIO = '{"kind": "static", "position": [NaN, 0, 0]}'
DAMAGED_MCAP = b"\x89MCAP0\r\n" + b"\x07" * 64
NOT_JSON5 = '{mode: "nonsense"}'
NOT_ZENOH = "--zenoh-config c.json5: not a Zenoh configuration"
NO_DISPLAY = {"DISPLAY": None}  # None: the variable is removed for the row
DRIVEN = "--robot katana --model-file model.json"  # a controller's valid start

# Per command: (id, argv after the command, files to create, environment, exit code,
# words the one line must hold). A file's content is text, bytes or fn(path) (folder,
# fifo); the folder holds demos.csv, model.json and log.mcap (tests/cli/conftest.py).
TABLES: dict[str, list[tuple]] = {
    "simulator": [
        ("robot-unknown", "--robot katana,nosuchbot", {}, {}, 2, "known robots: hoap3"),
        (
            "robot-env-unknown",
            "",
            {},
            {"ATTRACTOR_ROBOT": "nosuchbot"},
            2,
            "ATTRACTOR_ROBOT='nosuchbot'",
        ),
        ("task-unknown", "--task juggling", {}, {}, 2, "known tasks: hoap3_box"),
        ("rate-0", "--rate 0", {}, {}, 2, "--rate"),
        ("rate-above-physics", "--rate 241", {}, {}, 2, "<= 240"),
        ("rate-text", "--rate fast", {}, {}, 2, "--rate"),
        ("spacing-nan", "--spacing nan", {}, {}, 2, "--spacing"),
        ("lockstep-timeout-0", "--lockstep-timeout 0", {}, {}, 2, "--lockstep-timeout"),
        ("command-timeout-inf", "--command-timeout inf", {}, {}, 2, "--command-timeout"),
        ("duration-negative", "--duration -1", {}, {}, 2, "--duration"),
        ("scene-missing", "--scene no.yaml", {}, {}, 2, "no such file"),
        ("scene-folder", "--scene d", {"d": folder}, {}, 2, "folder"),
        ("scene-fifo", "--scene p.yaml", {"p.yaml": fifo}, {}, 2, "not a regular file"),
        ("scene-empty", "--scene e.yaml", {"e.yaml": ""}, {}, 2, "empty"),
        ("scene-not-json", "--scene s.json", {"s.json": "{oops"}, {}, 2, "not valid json"),
        ("scene-nan-position", "--scene s.json", {"s.json": NAN_SCENE}, {}, 2, "finite"),
        ("scene-text-position", "--scene s.json", {"s.json": TEXT_SCENE}, {}, 2, "finite"),
        ("scene-inf-size", "--scene s.yaml", {"s.yaml": INF_SIZE_SCENE}, {}, 2, "sizes"),
        ("json-under-file", "--json f/s.json", {"f": "x"}, {}, 2, "not a folder"),
        ("gui-without-display", "--gui", {}, NO_DISPLAY, 2, "display"),
        ("connect-port", "--zenoh-connect tcp/127.0.0.1:99999", {}, {}, 2, "--zenoh-connect"),
        ("listen-busy", "--zenoh-listen tcp/127.0.0.1:{busy}", {}, {}, 2, "already in use"),
        ("config-not-zenoh", "--zenoh-config c.json5", {"c.json5": NOT_JSON5}, {}, 2, NOT_ZENOH),
    ],
    "tracker": [
        ("position-nan", "--position nan,0,0", {}, {}, 2, "--position"),
        ("position-two-values", "--position 1,2", {}, {}, 2, "3 numbers"),
        ("positions-short", "--scenario shifts --positions '1,2,3;4,5'", {}, {}, 2, "4,5"),
        ("times-text", "--scenario shifts --times 0,soon", {}, {}, 2, "--times"),
        ("radius-0", "--scenario circle --radius 0", {}, {}, 2, "--radius"),
        ("speed-inf", "--scenario line --speed inf", {}, {}, 2, "--speed"),
        ("seed-negative", "--scenario random-walk --seed -1", {}, {}, 2, "--seed"),
        ("rate-0", "--rate 0", {}, {}, 2, "--rate"),
        ("rate-env-nan", "", {}, {"ATTRACTOR_RATE": "nan"}, 2, "ATTRACTOR_RATE"),
        ("latency-negative", "--latency -0.1", {}, {}, 2, "--latency"),
        ("noise-nan", "--noise nan", {}, {}, 2, "--noise"),
        ("camera-fov-180", "--camera-fov 180", {}, {}, 2, "--camera-fov"),
        ("camera-size-text", "--camera-size big", {}, {}, 2, "WIDTHxHEIGHT"),
        ("camera-position-nan", "--camera-position 0,nan,1", {}, {}, 2, "--camera-position"),
        ("scenario-unknown", "--scenario zigzag", {}, {}, 2, "known: static, shifts"),
        ("scenario-missing", "--scenario no.yaml", {}, {}, 2, "no such file"),
        ("scenario-folder", "--scenario d.yaml", {"d.yaml": folder}, {}, 2, "folder"),
        ("scenario-nan", "--scenario s.json", {"s.json": NAN_SCENARIO}, {}, 2, "finite"),
        ("scenario-empty", "--scenario s.yaml", {"s.yaml": ""}, {}, 2, "empty"),
        ("scenario-list", "--scenario s.json", {"s.json": "[1]"}, {}, 2, "mapping"),
        (
            "scenario-file-and-options",
            "--scenario s.json --radius 1",
            {"s.json": '{"kind": "static", "position": [0, 0, 0]}'},
            {},
            2,
            "named kind",
        ),
        ("target-slash", "--target a/b", {}, {}, 2, "--target"),
        ("task-unknown", "--task juggling", {}, {}, 2, "known tasks"),
        (
            "camera-scene-nan",
            "--source camera --scene s.json",
            {"s.json": NAN_SCENE},
            {},
            2,
            "finite",
        ),
        ("duration-0", "--duration 0", {}, {}, 2, "--duration"),
        ("json-folder", "--json d", {"d": folder}, {}, 2, "folder"),
    ],
    "controller": [
        ("model-file-missing", "--robot katana --model-file no.json", {}, {}, 2, "no such file"),
        (
            "json-is-model-file",
            "--robot katana --model-file model.json --json model.json",
            {},
            {},
            2,
            "would overwrite",
        ),
        *[
            (f"{flag}-{text}", f"{DRIVEN} --{flag} {text}", {}, {}, 2, f"--{flag}")
            for flag, text in [
                ("rate", "0"),
                ("rate", "nan"),
                ("status-rate", "0"),
                ("speed-factor", "nan"),
                ("max-speed", "0"),
                ("tolerance", "-0.001"),
                ("velocity-scale", "inf"),
                ("confidence-threshold", "high"),
                ("spacing", "nan"),
                ("target", "a*"),
            ]
        ],
        ("rate-env-0", DRIVEN, {}, {"ATTRACTOR_RATE": "0"}, 2, "ATTRACTOR_RATE"),
        (
            "fetch-timeout-0",
            "--robot katana --model katana_brick@production --fetch-timeout 0",
            {},
            {},
            2,
            "--fetch-timeout",
        ),
        (
            "robot-unknown",
            "--robot nosuchbot --model-file model.json",
            {},
            {},
            2,
            "known robots: hoap3",
        ),
        (
            "connect-protocol",
            f"{DRIVEN} --zenoh-connect carrier/pigeon",
            {},
            {},
            2,
            "unknown protocol 'carrier'",
        ),
    ],
    "trainer": [
        ("port-99999", "--port 99999", {}, {}, 2, "--port"),
        ("port-0", "--port 0", {}, {}, 2, "--port"),
        ("port-text", "--port http", {}, {}, 2, "--port"),
        ("port-env", "", {}, {"ATTRACTOR_PORT": "99999"}, 2, "ATTRACTOR_PORT='99999'"),
        ("port-busy", "--port {busy}", {}, {}, 2, "--port {busy}: port {busy}"),
        ("host-not-here", "--host 192.0.2.1", {}, {}, 2, "--host 192.0.2.1"),
        ("host-unknown", "--host nosuch.invalid", {}, {}, 2, "not an address"),
        ("data-dir-file", "--data-dir f", {"f": "x"}, {}, 2, "--data-dir f: is a file"),
        ("data-dir-under-file", "--data-dir f/d", {"f": "x"}, {}, 2, "not a folder"),
        # Not writable even by root: permissions alone (chmod) would not hold for root.
        ("data-dir-not-writable", "--data-dir /proc", {}, {}, 2, "cannot write in /proc"),
        ("executor-unknown", "--executor threads", {}, {}, 2, "--executor"),
        ("executor-no-port", "--executor dask://scheduler", {}, {}, 2, "dask://HOST:PORT"),
        ("workers-0", "--workers 0", {}, {}, 2, "--workers"),
        ("max-queued-negative", "--max-queued -1", {}, {}, 2, "--max-queued"),
        ("max-upload-mb-nan", "--max-upload-mb nan", {}, {}, 2, "--max-upload-mb"),
        ("max-samples-0", "--max-samples 0", {}, {}, 2, "--max-samples"),
        ("config-empty", "--zenoh-config e.json5", {"e.json5": ""}, {}, 2, "--zenoh-config"),
        ("log-level", "--log-level loud", {}, {}, 2, "--log-level"),
    ],
    "recorder": [
        ("out-exists", "--out log.mcap --duration 1", {}, {}, 2, "--force"),
        ("duration-nan", "--out new.mcap --duration nan", {}, {}, 2, "--duration"),
        ("topics-invalid", "--out new.mcap --topics 'a?b'", {}, {}, 2, "key expression"),
        ("chunk-bytes-0", "--out new.mcap --chunk-bytes 0", {}, {}, 2, "--chunk-bytes"),
        ("json-is-out", "--out new.mcap --json new.mcap", {}, {}, 2, "same file"),
        (
            "listen-busy",
            "--out new.mcap --duration 1 --zenoh-listen tcp/127.0.0.1:{busy}",
            {},
            {},
            2,
            "--zenoh-listen tcp/127.0.0.1:{busy}: port {busy}",
        ),
    ],
    "viewer": [
        ("log-not-mcap", "--log demos.csv", {}, {}, 2, "not an MCAP file"),
        ("log-empty", "--log e.mcap", {"e.mcap": ""}, {}, 2, "empty"),
        ("log-damaged", "--log g.mcap", {"g.mcap": DAMAGED_MCAP}, {}, 2, "damaged"),
        ("log-missing", "--log no.mcap", {}, {}, 2, "no such file"),
        ("log-folder", "--log d", {"d": folder}, {}, 2, "folder"),
        ("rate-below-range", "--rate 5", {}, {}, 2, ">= 10"),
        ("rate-nan", "--rate nan", {}, {}, 2, "--rate"),
        ("trail-seconds-0", "--trail-seconds 0", {}, {}, 2, "--trail-seconds"),
        ("screenshot-size-small", "--screenshot-size 10x10", {}, {}, 2, "--screenshot-size"),
        ("screenshot-size-text", "--screenshot-size big", {}, {}, 2, "WIDTHxHEIGHT"),
        ("screenshot-delay-negative", "--screenshot-delay -1", {}, {}, 2, "--screenshot-delay"),
        ("screenshot-under-file", "--screenshot f/s.png", {"f": "x"}, {}, 2, "not a folder"),
        ("model-file-not-json", "--model-file b.json", {"b.json": "{"}, {}, 2, "not JSON"),
        ("model-file-missing", "--model-file no.json", {}, {}, 2, "no such file"),
        ("demos-missing", "--demos no.csv", {}, {}, 2, "no such file"),
        ("json-is-model", "--model-file model.json --json model.json", {}, {}, 2, "overwrite"),
        ("duration-0", "--duration 0", {}, {}, 2, "--duration"),
        ("prefix-wildcard", "--prefix 'a/*'", {}, {}, 2, "prefix"),
        ("host-not-here", "--host 192.0.2.1", {}, {}, 2, "--host 192.0.2.1"),
    ],
    "robots": [
        ("robot-unknown", "--robot r2d2", {}, {}, 2, "known robots: hoap3"),
        ("json-folder", "--json d", {"d": folder}, {}, 2, "folder"),
    ],
    "bus": [
        ("listen-port-99999", "--listen tcp/127.0.0.1:99999", {}, {}, 2, "--listen"),
        ("listen-port-0", "--listen tcp/127.0.0.1:0", {}, {}, 2, "port '0'"),
        ("listen-no-protocol", "--listen 127.0.0.1:7447", {}, {}, 2, "PROTOCOL/ADDRESS"),
        ("listen-udp", "--listen udp/127.0.0.1:7447", {}, {}, 2, "tcp/HOST:PORT"),
        ("listen-no-port", "--listen tcp/127.0.0.1", {}, {}, 2, "tcp/HOST:PORT"),
        (
            "listen-busy",
            "--listen tcp/127.0.0.1:{busy}",
            {},
            {},
            2,
            "--listen tcp/127.0.0.1:{busy}: port {busy}",
        ),
        (
            "connect-busy",
            "--zenoh-connect tcp/127.0.0.1:{busy}",
            {},
            {},
            2,
            "--zenoh-connect tcp/127.0.0.1:{busy}: port {busy}",
        ),
        (
            "listen-env",
            "",
            {},
            {"ATTRACTOR_LISTEN": "tcp/127.0.0.1:70000"},
            2,
            "ATTRACTOR_LISTEN",
        ),
        ("connect-protocol", "--zenoh-connect quick/x:1", {}, {}, 2, "unknown protocol"),
        ("config-not-zenoh", "--zenoh-config c.json5", {"c.json5": NOT_JSON5}, {}, 2, NOT_ZENOH),
    ],
    "replay": [
        ("connect-port", "log.mcap --zenoh-connect tcp/127.0.0.1:0", {}, {}, 2, "--zenoh-connect"),
        ("settle-nan", "log.mcap --settle nan", {}, {}, 2, "--settle"),
        (
            "listen-busy",
            "log.mcap --zenoh-listen tcp/127.0.0.1:{busy}",
            {},
            {},
            2,
            "--zenoh-listen tcp/127.0.0.1:{busy}: port {busy}",
        ),
    ],
    "inspect": [
        ("missing", "no.mcap", {}, {}, 2, "no such file"),
        ("empty", "e.mcap", {"e.mcap": ""}, {}, 2, "empty, not an MCAP file"),
        ("not-mcap", "demos.csv", {}, {}, 2, "not an MCAP file"),
        ("folder", "d", {"d": folder}, {}, 2, "folder"),
        ("json-is-the-log", "log.mcap --json log.mcap", {}, {}, 2, "--json"),
    ],
    "alive": [
        ("service-unknown", "controler", {}, {}, 2, "known services: bus"),
        ("timeout-0", "--timeout 0", {}, {}, 2, "--timeout"),
        ("timeout-nan", "--timeout nan", {}, {}, 2, "--timeout"),
        ("connect-port", "--zenoh-connect tcp/127.0.0.1:65536", {}, {}, 2, "--zenoh-connect"),
    ],
    "up": [
        ("without-unknown", "--without nosuchservice", {}, {}, 2, "unknown service"),
        ("without-empty", "--without ,", {}, {}, 2, "--without"),
        ("robot-unknown", "--robot nosuchbot", {}, {}, 2, "known robots: hoap3"),
        ("task-unknown", "--task juggling", {}, {}, 2, "known tasks"),
        ("scenario-unknown", "--scenario zigzag", {}, {}, 2, "known: static"),
        ("scenario-nan", "--scenario s.json", {"s.json": NAN_SCENARIO}, {}, 2, "finite"),
        ("scenario-missing", "--scenario no.yaml", {}, {}, 2, "no such file"),
        ("target-slash", "--target a/b", {}, {}, 2, "--target"),
        ("record-exists", "--record log.mcap", {}, {}, 2, "--record log.mcap: exists"),
        ("record-folder", "--record d", {"d": folder}, {}, 2, "folder"),
        ("data-dir-file", "--data-dir f", {"f": "x"}, {}, 2, "--data-dir f: is a file"),
        ("data-dir-not-writable", "--data-dir /proc/sys", {}, {}, 2, "cannot write in"),
        ("trainer-port-99999", "--trainer-port 99999", {}, {}, 2, "--trainer-port"),
        ("trainer-port-busy", "--trainer-port {busy}", {}, {}, 2, "--trainer-port {busy}"),
        ("trainer-host-not-here", "--trainer-host 192.0.2.1", {}, {}, 2, "--trainer-host"),
        ("grace-negative", "--grace -1", {}, {}, 2, "--grace"),
        ("connect-port", "--zenoh-connect tcp/127.0.0.1:99999", {}, {}, 2, "--zenoh-connect"),
        ("child-rate-env", "", {}, {"ATTRACTOR_RATE": "0"}, 2, "ATTRACTOR_RATE='0'"),
        ("child-duration-env", "", {}, {"ATTRACTOR_DURATION": "nan"}, 2, "it would start"),
        ("without-env", "", {}, {"ATTRACTOR_WITHOUT": "gui"}, 2, "ATTRACTOR_WITHOUT"),
    ],
    "demo": [
        ("robot-unknown", "--robot nosuchbot --headless", {}, {}, 2, "known robots: hoap3"),
        ("robot-without-task", "--robot kuka_iiwa --headless", {}, {}, 2, "no task"),
        ("task-of-another-robot", "--robot hoap3 --task katana_brick", {}, {}, 2, "katana's"),
        ("shift-two-values", "--shift 0.01,0.02", {}, {}, 2, "DX,DY,DZ"),
        ("shift-nan", "--shift nan,0,0", {}, {}, 2, "--shift"),
        ("shift-after-negative", "--shift-after -1", {}, {}, 2, "--shift-after"),
        ("json-under-file", "--json f/s.json", {"f": "x"}, {}, 2, "not a folder"),
        ("record-exists", "--record log.mcap", {}, {}, 2, "exists"),
        ("data-dir-file", "--data-dir f", {"f": "x"}, {}, 2, "--data-dir"),
        ("trainer-port-busy", "--trainer-port {busy}", {}, {}, 2, "already in use"),
        ("child-rate-env", "--headless", {}, {"ATTRACTOR_RATE": "0"}, 2, "ATTRACTOR_RATE"),
    ],
    "teach": [
        ("task-unknown", "--task juggling --out t.mcap", {}, {}, 2, "known tasks"),
        ("robot-unknown", "--paths demos.csv --robot r2d2 --out t.mcap", {}, {}, 2, "r2d2"),
        ("rate-0", "--task katana_brick --out t.mcap --rate 0", {}, {}, 2, "--rate"),
        ("demos-0", "--task katana_brick --out t.mcap --demos 0", {}, {}, 2, "--demos"),
        ("seed-negative", "--task katana_brick --out t.mcap --seed -1", {}, {}, 2, "--seed"),
        ("timeout-0", "--task katana_brick --out t.mcap --timeout 0", {}, {}, 2, "--timeout"),
        (
            "target-position-two-values",
            "--paths demos.csv --robot katana --out t.mcap --target-position 1,2",
            {},
            {},
            2,
            "--target-position",
        ),
        ("target-wildcard", "--task katana_brick --out t.mcap --target '#'", {}, {}, 2, "--target"),
        ("paths-missing", "--paths no.csv --robot katana --out t.mcap", {}, {}, 2, "no such file"),
        (
            "paths-2d",
            "--paths demos.csv --robot katana --out t.mcap",
            {},
            {},
            2,
            "paths are 3-D",
        ),
        (
            "out-is-paths",
            "--paths demos.csv --robot katana --out demos.csv",
            {},
            {},
            2,
            "overwrite",
        ),
    ],
    "demos-from-log": [
        ("log-not-mcap", "demos.csv --robot katana --out d.csv", {}, {}, 2, "not an MCAP"),
        ("log-empty", "e.mcap --robot katana --out d.csv", {"e.mcap": ""}, {}, 2, "empty"),
        (
            "log-damaged",
            "g.mcap --robot katana --out d.csv",
            {"g.mcap": DAMAGED_MCAP},
            {},
            2,
            "damaged",
        ),
        ("log-missing", "no.mcap --robot katana --out d.csv", {}, {}, 2, "no such file"),
        ("robot-unknown", "log.mcap --robot r2d2 --out d.csv", {}, {}, 2, "known robots"),
        ("out-is-log", "log.mcap --robot katana --out log.mcap", {}, {}, 2, "overwrite"),
        (
            "target-frame-slash",
            "log.mcap --robot katana --out d.csv --target-frame a/b",
            {},
            {},
            2,
            "--target-frame",
        ),
    ],
}
# Services run until stopped: a duration ends them should a check go missing.
DURATION = {"simulator": "0.5", "tracker": "0.5", "controller": "0.5", "viewer": "0.5"}

CASES = [
    pytest.param(command, *row, id=f"{command}/{row[0]}")
    for command, rows in TABLES.items()
    for row in rows
]


@pytest.fixture(scope="module")
def busy_port() -> Iterator[int]:
    """A port another process listens on, for as long as the module runs."""
    listener = subprocess.Popen(
        [sys.executable, "-c", LISTENER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        yield int(listener.stdout.readline())
    finally:
        listener.kill()  # by its pid: the one process this fixture started
        listener.wait(10)


LISTENER = """
import socket, sys
server = socket.socket()
server.bind(("127.0.0.1", 0))
server.listen()
print(server.getsockname()[1], flush=True)
sys.stdin.read()  # until killed
"""


def argv_of(command: str, line: str, busy: int) -> list[str]:
    argv = [command, *shlex.split(line.format(busy=busy))]
    duration = DURATION.get(command)
    if duration and "--duration" not in argv:
        argv += ["--duration", duration]
    return argv


def children() -> set[int]:
    return {p.pid for p in psutil.Process().children(recursive=True)}


@pytest.mark.parametrize(("command", "name", "line", "files", "env", "code", "words"), CASES)
def test_bad_input(
    command, name, line, files, env, code, words, workdir, learned, busy_port, monkeypatch, capsys
):
    make_files(workdir, files, learned)
    # A bus of its own (no hub on it): nothing here may reach anyone else's.
    monkeypatch.setenv("ATTRACTOR_ZENOH_CONNECT", free_endpoint())
    monkeypatch.setenv("ATTRACTOR_HUB_FALLBACK", "0")
    for variable, value in env.items():
        if value is None:
            monkeypatch.delenv(variable, raising=False)
        else:
            monkeypatch.setenv(variable, value)
    before, processes = snapshot(workdir), children()
    assert main(argv_of(command, line, busy_port)) == code
    err = capsys.readouterr().err
    lines = [text for text in err.splitlines() if text.strip()]
    assert len(lines) == 1, err
    assert "error" in lines[0].lower() and words.format(busy=busy_port) in lines[0], err
    assert "Traceback" not in err
    assert snapshot(workdir) == before
    assert children() <= processes, "a process was left running"


def test_every_service_and_workflow_command_has_a_table():
    from shared.cli.commands import COMMANDS

    learning = {"fit", "rollout", "plot", "examples", "dmp-fit", "bench", "docs"}
    covered = set(TABLES) | {"record"}  # record: tests/cli/test_bad_input.py
    assert set(COMMANDS) - learning <= covered


# ---- the same through real processes: the services' own entry points -------------------


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *args],
        cwd=REPO,
        env=child_env(free_endpoint(), isolated=True),
        capture_output=True,
        text=True,
        timeout=60,
    )


def test_a_trainer_on_a_taken_port_is_one_line(busy_port):
    result = run("-m", "services.trainer", "--port", str(busy_port))
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip() == (
        f"error: --host 127.0.0.1 --port {busy_port}: port {busy_port} on 127.0.0.1 is "
        "already in use"
    )


def test_a_hub_on_a_taken_port_is_one_line(busy_port):
    result = run("-m", "shared.cli", "bus", "--listen", f"tcp/127.0.0.1:{busy_port}")
    assert result.returncode == 2, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert f"--listen tcp/127.0.0.1:{busy_port}: port {busy_port}" in result.stderr


def test_a_failure_while_running_is_exit_1_and_one_line(caplog):
    from shared.bus.lifecycle import run_service
    from shared.bus.settings import BusSettings

    def body(ctx) -> None:
        raise RuntimeError("the HTTP server stopped")

    settings = BusSettings(connect=[free_endpoint()], hub_fallback=False)
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        assert run_service("trainer", body, settings) == 1
    finally:  # run_service installs a service's stop handlers: give pytest its own back
        for number, handler in handlers.items():
            signal.signal(number, handler)
    failed = [r for r in caplog.records if "failed" in r.getMessage()]
    assert [r.getMessage() for r in failed] == [
        "trainer failed: RuntimeError: the HTTP server stopped"
    ]
    assert failed[0].exc_info is None  # no traceback
