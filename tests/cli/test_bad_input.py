"""Bad input to every command: exit code, a one-line message naming the problem, and no
file created, changed or removed (hashes of the whole folder before and after).

Each case runs `shared.cli.main.main(argv)` in-process; the few that need a real process
(tracebacks, signals) are at the end.
"""

import copy
import hashlib
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from shared.cli.main import main
from shared.launch.environment import REPO


def mutated(change):
    """A model file: the valid one with `change(data)` applied."""

    def make(learned):
        data = copy.deepcopy(learned["model"])
        change(data)
        return json.dumps(data)

    return make


def _set(path, value):
    def change(data):
        *parents, last = path
        for key in parents:
            data = data[key]
        data[last] = value

    return change


def _asymmetric(data):
    data["covariances"][0][0][1] += 1.0


def _not_positive_definite(data):
    size = len(data["covariances"][0])
    data["covariances"][0] = [[1.0 if i == j else 2.0 for j in range(size)] for i in range(size)]


def _priors_unnormalised(data):
    data["priors"] = [p * 2 for p in data["priors"]]


def _negative_prior(data):
    data["priors"][0], data["priors"][1] = -0.1, data["priors"][1] + data["priors"][0] + 0.1


def _csv(header, rows):
    return header + "\n" + "\n".join(rows) + "\n"


def _demo_rows(value=lambda i, n: (n * 0.1, -5 + n * 0.1, 3 - n * 0.1), n=20, demo=0):
    return [",".join([str(demo), *map(repr, value(demo, k))]) for k in range(n)]


STILL = _csv("demo,t,x1,x2", _demo_rows(lambda i, k: (k * 0.1, 1.0, 2.0)))
HUGE = _csv("demo,t,x1,x2", _demo_rows(lambda i, k: (k * 0.1, k * 1e200, 1e200)))
TINY_STEPS = _csv("demo,t,x1,x2", _demo_rows(lambda i, k: (k * 1e-300, k * 1e10, 1.0)))
OFFSET = _csv("demo,t,x1,x2", _demo_rows(lambda i, k: (k * 0.1, 1e9 + k * 1e-5, 1e9)))
MIXED_SCALES = _csv(
    "demo,t,x1,x2",
    [
        row
        for demo in range(3)
        for row in _demo_rows(
            lambda i, k: (k * 1e80, (-5 * 0.9**k + i * 0.1) * 1e95, 1e95 * math.sin(k)),
            n=30,
            demo=demo,
        )
    ],
)
DUPLICATE = _csv("demo,t,x1,x2,x1", [r + ",0" for r in _demo_rows()])
SEMICOLON = _csv("demo;t;x1;x2", [r.replace(",", ";") for r in _demo_rows()])


def fifo(path):
    os.mkfifo(path)


def folder(path):
    path.mkdir()


def symlink_to(target):
    return lambda path: path.symlink_to(target)


# (id, argv, files to create first {name: text | bytes | fn(path) | fn(learned) -> text},
#  environment, exit code, words the message must hold)
CASES = [
    # ---- fit: files
    ("fit-out-is-demos", "fit demos.csv --out demos.csv", {}, {}, 2, "would overwrite"),
    ("fit-json-is-out", "fit demos.csv --out m.json --json m.json", {}, {}, 2, "same file"),
    (
        "fit-out-link-to-demos",
        "fit demos.csv --out l.csv",
        {"l.csv": symlink_to("demos.csv")},
        {},
        2,
        "would overwrite",
    ),
    (
        "fit-json-is-demos-by-path",
        "fit demos.csv --out m.json --json ./x/../demos.csv",
        {"x": folder},
        {},
        2,
        "would overwrite",
    ),
    ("fit-missing-demos", "fit nothere.csv --out m.json", {}, {}, 2, "no such file"),
    ("fit-demos-folder", "fit d --out m.json", {"d": folder}, {}, 2, "folder"),
    ("fit-demos-fifo", "fit p.csv --out m.json", {"p.csv": fifo}, {}, 2, "not a regular file"),
    ("fit-out-folder", "fit demos.csv --out d", {"d": folder}, {}, 2, "folder"),
    ("fit-out-under-file", "fit demos.csv --out f/m.json", {"f": "x"}, {}, 2, "not a folder"),
    (
        "fit-json-under-file",
        "fit demos.csv --out m.json --json f/r.json",
        {"f": "x"},
        {},
        2,
        "not a folder",
    ),
    ("fit-out-dot", "fit demos.csv --out .", {}, {}, 2, "folder"),
    ("fit-out-trailing-slash", "fit demos.csv --out new/", {}, {}, 2, "folder"),
    ("fit-out-name-too-long", f"fit demos.csv --out {'m' * 300}.json", {}, {}, 2, "too long"),
    ("fit-out-empty", "fit demos.csv --out ''", {}, {}, 2, "folder"),
    # ---- fit: CSV dialects and degenerate data
    (
        "fit-duplicate-column",
        "fit dup.csv --out m.json",
        {"dup.csv": DUPLICATE},
        {},
        2,
        "'x1' twice",
    ),
    ("fit-semicolons", "fit s.csv --out m.json", {"s.csv": SEMICOLON}, {}, 2, "semicolons"),
    (
        "fit-not-utf8",
        "fit b.csv --out m.json",
        {"b.csv": b"demo,t,x1\n0,0,1\n0,1,\xff\n"},
        {},
        2,
        "line 3",
    ),
    ("fit-empty", "fit e.csv --out m.json", {"e.csv": ""}, {}, 2, "empty"),
    ("fit-header-only", "fit h.csv --out m.json", {"h.csv": "demo,t,x1\n"}, {}, 2, "no samples"),
    ("fit-no-motion", "fit s.csv --out m.json", {"s.csv": STILL}, {}, 2, "does not move"),
    ("fit-overflowing-scale", "fit h.csv --out m.json", {"h.csv": HUGE}, {}, 2, "rescale"),
    ("fit-tiny-time-steps", "fit t.csv --out m.json", {"t.csv": TINY_STEPS}, {}, 2, "velocities"),
    (
        "fit-scales-defeat-arithmetic",
        "fit m.csv --out m.json --quiet",
        {"m.csv": MIXED_SCALES},
        {},
        2,
        "rescale",
    ),
    (
        "fit-motion-lost-in-offset",
        "fit o.csv --out m.json",
        {"o.csv": OFFSET},
        {},
        2,
        "too little motion",
    ),
    # ---- fit: numbers
    ("fit-target-nan", "fit demos.csv --out m.json --target nan,1", {}, {}, 2, "--target"),
    ("fit-target-text", "fit demos.csv --out m.json --target a,b", {}, {}, 2, "--target"),
    (
        "fit-target-inf-negative",
        "fit demos.csv --out m.json --target -inf,1",
        {},
        {},
        2,
        "--target",
    ),
    ("fit-target-dimension", "fit demos.csv --out m.json --target -1,2,3", {}, {}, 2, "dimension"),
    ("fit-k-max-1", "fit demos.csv --out m.json --k-max 1", {}, {}, 2, "k_max"),
    ("fit-k-max-fraction", "fit demos.csv --out m.json --k-max 2.5", {}, {}, 2, "--k-max"),
    ("fit-k-max-nan", "fit demos.csv --out m.json --k-max nan", {}, {}, 2, "--k-max"),
    ("fit-k-min-above-k-max", "fit demos.csv --out m.json --k-min 5 --k-max 3", {}, {}, 2, "k_min"),
    ("fit-mesh-0", "fit demos.csv --out m.json --mesh 0", {}, {}, 2, "mesh_per_dim"),
    ("fit-seed-negative", "fit demos.csv --out m.json --seed -1", {}, {}, 2, "random_state"),
    ("fit-restarts-0", "fit demos.csv --out m.json --restarts 0", {}, {}, 2, "restarts"),
    # ---- rollout: files
    (
        "rollout-out-is-model",
        "rollout model.json --start 1,1 --dt 0.1 --steps 5 --out model.json",
        {},
        {},
        2,
        "would overwrite",
    ),
    (
        "rollout-json-is-out",
        "rollout model.json --start 1,1 --dt 0.1 --steps 5 --out t.csv --json t.csv",
        {},
        {},
        2,
        "same file",
    ),
    (
        "rollout-out-under-file",
        "rollout model.json --start 1,1 --dt 0.1 --steps 5 --out f/t.csv",
        {"f": "x"},
        {},
        2,
        "not a folder",
    ),
    (
        "rollout-missing-model",
        "rollout no.json --start 1,1 --dt 0.1 --steps 5 --out t.csv",
        {},
        {},
        2,
        "no such file",
    ),
    # ---- rollout: numbers
    *[
        (
            f"rollout-dt-{text}",
            f"rollout model.json --start 1,1 --dt {text} --steps 5 --out t.csv",
            {},
            {},
            2,
            "--dt",
        )
        for text in ("nan", "inf", "0", "-1", "abc", "-inf")
    ],
    *[
        (
            f"rollout-steps-{text}",
            f"rollout model.json --start 1,1 --dt 0.1 --steps {text} --out t.csv",
            {},
            {},
            2,
            "--steps",
        )
        for text in ("0", "-3", "1e12", "2.5", "nan")
    ],
    (
        "rollout-start-nan",
        "rollout model.json --start nan,1 --dt 0.1 --steps 5 --out t.csv",
        {},
        {},
        2,
        "--start",
    ),
    (
        "rollout-start-empty",
        "rollout model.json --start , --dt 0.1 --steps 5 --out t.csv",
        {},
        {},
        2,
        "--start",
    ),
    (
        "rollout-start-dimension",
        "rollout model.json --start -5,3,1 --dt 0.1 --steps 5 --out t.csv",
        {},
        {},
        2,
        "dimension",
    ),
    (
        "rollout-time-overflows",
        "rollout model.json --start 1,1 --dt 1e308 --steps 10 --out t.csv",
        {},
        {},
        2,
        "overflows",
    ),
    (
        "rollout-diverges",
        "rollout model.json --start -5,3 --dt 1e6 --steps 50 --out t.csv",
        {},
        {},
        2,
        "not finite",
    ),
    # ---- rollout: model files
    *[
        (
            f"rollout-model-{name}",
            "rollout bad.json --start 1,1 --dt 0.1 --steps 5 --out t.csv",
            {"bad.json": content},
            {},
            2,
            words,
        )
        for name, content, words in [
            ("list", "[1, 2]", "not an object"),
            ("not-json", "{oops", "not JSON"),
            ("not-utf8", b'{"a":\n "\xff"}', "line 2"),
            ("empty", "", "not JSON"),
            ("format", mutated(_set(["format"], "other")), "not an Attractor model"),
            ("version-string", mutated(_set(["format_version"], "1")), "string"),
            ("version-2", mutated(_set(["format_version"], 2)), "version 2"),
            (
                "nan-covariance",
                mutated(_set(["covariances", 0, 0, 0], float("nan"))),
                "covariances",
            ),
            ("asymmetric", mutated(_asymmetric), "symmetric"),
            ("not-positive-definite", mutated(_not_positive_definite), "positive definite"),
            ("negative-prior", mutated(_negative_prior), "negative"),
            ("priors-sum", mutated(_priors_unnormalised), "sum to"),
            ("index-out-of-range", mutated(_set(["attractor_components"], [99])), "out of range"),
            (
                "background-out-of-range",
                mutated(_set(["background_components"], [-1])),
                "out of range",
            ),
            ("no-attractors", mutated(_set(["attractors"], [])), "attractors"),
            ("attractors-missing", mutated(lambda d: d.pop("attractors")), "attractors"),
            ("dim-zero", mutated(_set(["dim"], 0)), "dim"),
            ("means-text", mutated(_set(["means", 0, 0], "x")), "means"),
            ("means-shape", mutated(lambda d: d["means"].pop()), "means"),
            ("options-bad", mutated(_set(["options", "k_max"], -3)), "k_max"),
            ("report-not-object", mutated(_set(["report"], 3)), "report"),
        ]
    ],
    # ---- plot
    ("plot-out-is-model", "plot model.json --out model.json", {}, {}, 2, "would overwrite"),
    (
        "plot-out-is-demos",
        "plot model.json --out demos.csv --demos demos.csv",
        {},
        {},
        2,
        "would overwrite",
    ),
    ("plot-json-is-out", "plot model.json --out f.png --json f.png", {}, {}, 2, "same file"),
    ("plot-unknown-image-type", "plot model.json --out f.xyz", {}, {}, 2, ".xyz"),
    ("plot-missing-demos", "plot model.json --out f.png --demos no.csv", {}, {}, 2, "no such file"),
    (
        "plot-demos-dimension",
        "plot model.json --out f.png --demos d3.csv",
        {"d3.csv": _csv("demo,t,x1,x2,x3", [r + ",1" for r in _demo_rows()])},
        {},
        2,
        "dimension",
    ),
    (
        "plot-nan-model",
        "plot bad.json --out f.png",
        {"bad.json": mutated(_set(["means", 0, 0], float("nan")))},
        {},
        2,
        "means",
    ),
    ("plot-out-under-file", "plot model.json --out f/p.png", {"f": "x"}, {}, 2, "not a folder"),
    ("plot-out-folder", "plot model.json --out d", {"d": folder}, {}, 2, "folder"),
    ("plot-missing-model", "plot no.json --out f.png", {}, {}, 2, "no such file"),
    ("plot-model-list", "plot l.json --out f.png", {"l.json": "[]"}, {}, 2, "not an object"),
    (
        "plot-model-priors",
        "plot bad.json --out f.png",
        {"bad.json": mutated(_priors_unnormalised)},
        {},
        2,
        "sum to",
    ),
    ("plot-demos-folder", "plot model.json --out f.png --demos d", {"d": folder}, {}, 2, "folder"),
    (
        "plot-demos-not-utf8",
        "plot model.json --out f.png --demos b.csv",
        {"b.csv": b"demo,t,x1,x2\n\xfe\n"},
        {},
        2,
        "line 2",
    ),
    (
        "plot-demos-still",
        "plot model.json --out f.png --demos s.csv",
        {"s.csv": STILL},
        {},
        2,
        "does not move",
    ),
    (
        "rollout-model-folder",
        "rollout d --start 1,1 --dt 0.1 --steps 5 --out t.csv",
        {"d": folder},
        {},
        2,
        "folder",
    ),
    (
        "rollout-model-fifo",
        "rollout p.json --start 1,1 --dt 0.1 --steps 5 --out t.csv",
        {"p.json": fifo},
        {},
        2,
        "not a regular file",
    ),
    # ---- examples, the learning core's demo (refused before any fit)
    ("demo-out-dir-is-file", "examples --out-dir f", {"f": "x"}, {}, 2, "not a folder"),
    (
        "demo-json-under-file",
        "examples --out-dir o --json f/s.json",
        {"f": "x"},
        {},
        2,
        "not a folder",
    ),
    ("demo-quiet-env", "examples --out-dir o", {}, {"ATTRACTOR_QUIET": "perhaps"}, 2, "--quiet"),
    ("demo-out-dir-under-file", "examples --out-dir f/o", {"f": "x"}, {}, 2, "not a folder"),
    ("demo-json-folder", "examples --out-dir o --json d", {"d": folder}, {}, 2, "folder"),
    (
        "demo-out-dir-holds-a-folder",
        "examples --out-dir o",
        {"o": folder, "o/sshape_2d.json": folder},
        {},
        2,
        "folder",
    ),
    # ---- record (refused before the bus opens)
    ("record-existing-out", "record --out log.mcap", {}, {}, 2, "--force"),
    ("record-existing-out-env", "record", {}, {"ATTRACTOR_OUT": "log.mcap"}, 2, "--force"),
    ("record-json-is-out", "record --out new.mcap --json new.mcap", {}, {}, 2, "same file"),
    (
        "record-json-is-out-forced",
        "record --out log.mcap --json log.mcap --force",
        {},
        {},
        2,
        "same file",
    ),
    ("record-out-folder", "record --out d", {"d": folder}, {}, 2, "folder"),
    ("record-out-under-file", "record --out f/x.mcap", {"f": "x"}, {}, 2, "not a folder"),
    *[
        (f"record-{flag}-{text}", f"record --out new.mcap --{flag} {text}", {}, {}, 2, flag)
        for flag, text in [
            ("flush-interval", "-1"),
            ("flush-interval", "0"),
            ("flush-interval", "nan"),
            ("duration", "nan"),
            ("duration", "inf"),
            ("duration", "-1"),
            ("duration", "0"),
            ("chunk-bytes", "0"),
            ("chunk-bytes", "x"),
            ("topics", "a//b"),
            ("topics", "a?b"),
            ("topics", ","),
            ("log-level", "loud"),
        ]
    ],
    (
        "record-log-level-env",
        "record --out new.mcap",
        {},
        {"ATTRACTOR_LOG_LEVEL": "loud"},
        2,
        "ATTRACTOR_LOG_LEVEL",
    ),
    (
        "record-duration-env",
        "record --out new.mcap",
        {},
        {"ATTRACTOR_DURATION": "nan"},
        2,
        "--duration",
    ),
    ("record-force-env", "record --out new.mcap", {}, {"ATTRACTOR_FORCE": "sure"}, 2, "--force"),
    # ---- replay
    ("replay-not-mcap", "replay demos.csv", {}, {}, 2, "not an MCAP"),
    ("replay-empty-file", "replay e.mcap", {"e.mcap": ""}, {}, 2, "not an MCAP"),
    (
        "replay-damaged",
        "replay g.mcap --settle 0",
        {"g.mcap": b"\x89MCAP0\r\n" + b"\x07" * 64},
        {},
        2,
        "damaged",
    ),
    ("replay-missing", "replay no.mcap", {}, {}, 2, "no such file"),
    ("replay-folder", "replay d", {"d": folder}, {}, 2, "folder"),
    ("replay-json-is-log", "replay log.mcap --json log.mcap", {}, {}, 2, "would overwrite"),
    (
        "replay-json-under-file",
        "replay log.mcap --json f/r.json",
        {"f": "x"},
        {},
        2,
        "not a folder",
    ),
    *[
        (f"replay-rate-{text}", f"replay log.mcap --rate {text}", {}, {}, 2, "--rate")
        for text in ("0", "-1", "nan", "inf")
    ],
    ("replay-settle-negative", "replay log.mcap --settle -1", {}, {}, 2, "--settle"),
    ("replay-topics-invalid", "replay log.mcap --topics a//b", {}, {}, 2, "key expression"),
    ("replay-rate-env", "replay log.mcap", {}, {"ATTRACTOR_RATE": "0"}, 2, "--rate"),
    ("replay-max-env", "replay log.mcap", {}, {"ATTRACTOR_MAX": "maybe"}, 2, "--max"),
    ("replay-topics-env", "replay log.mcap", {}, {"ATTRACTOR_TOPICS": "a?b"}, 2, "key expression"),
    (
        "replay-json-env-is-log",
        "replay log.mcap",
        {},
        {"ATTRACTOR_JSON": "log.mcap"},
        2,
        "would overwrite",
    ),
    (
        "replay-log-level-env",
        "replay log.mcap",
        {},
        {"ATTRACTOR_LOG_LEVEL": "loud"},
        2,
        "ATTRACTOR_LOG_LEVEL",
    ),
    ("replay-prefix-invalid", "replay log.mcap --prefix a//b", {}, {}, 2, "prefix"),
    ("replay-zenoh-mode-env", "replay log.mcap", {}, {"ATTRACTOR_ZENOH_MODE": "bogus"}, 2, "mode"),
    ("record-prefix-env", "record --out new.mcap", {}, {"ATTRACTOR_PREFIX": "x/*"}, 2, "prefix"),
    (
        "replay-zenoh-config-missing",
        "replay log.mcap --zenoh-config no.json5",
        {},
        {},
        2,
        "no such file",
    ),
    (
        "bus-zenoh-config-env-missing",
        "bus",
        {},
        {"ATTRACTOR_ZENOH_CONFIG": "no.json5"},
        2,
        "no such file",
    ),
    # ---- bus
    ("bus-log-level", "bus --log-level loud", {}, {}, 2, "--log-level"),
    ("bus-log-level-env", "bus", {}, {"ATTRACTOR_LOG_LEVEL": "loud"}, 2, "ATTRACTOR_LOG_LEVEL"),
    ("bus-no-tcp-endpoint", "bus --zenoh-connect udp/127.0.0.1:1", {}, {}, 2, "--listen"),
    # ---- bench (refused before any measurement)
    ("bench-lasa-repetitions-0", "bench lasa --repetitions 0", {}, {}, 2, "--repetitions"),
    ("bench-lasa-out-dir-file", "bench lasa --out-dir f", {"f": "x"}, {}, 2, "not a folder"),
    ("bench-systems-tests-0", "bench systems --tests 0", {}, {}, 2, "--tests"),
    ("bench-systems-sigma2-nan", "bench systems --sigma2 nan", {}, {}, 2, "--sigma2"),
    ("bench-runtime-json-folder", "bench runtime --json d", {"d": folder}, {}, 2, "folder"),
    ("bench-runtime-robots-text", "bench runtime --robots 1,x", {}, {}, 2, "--robots"),
    ("bench-dmp-seed-text", "bench dmp --seed x", {}, {}, 2, "--seed"),
    ("bench-bus-json-under-file", "bench bus --json f/b.json", {"f": "x"}, {}, 2, "not a folder"),
    # ---- docs (refused before anything is rendered)
    ("docs-out-file", "docs --out f", {"f": "x"}, {}, 2, "not a folder"),
    ("docs-check-out-file", "docs --check --out f", {"f": "x"}, {}, 2, "not a folder"),
    ("docs-check-env", "docs --out d", {}, {"ATTRACTOR_CHECK": "maybe"}, 2, "--check"),
    # ---- the command line itself
    ("no-command", "", {}, {}, 2, "COMMAND"),
    ("unknown-command", "frobnicate", {}, {}, 2, "frobnicate"),
    (
        "unknown-flag",
        "rollout model.json --start 1,1 --dt 1 --steps 1 --out t.csv --bogus",
        {},
        {},
        2,
        "--bogus",
    ),
]


def cli(line: str) -> int:
    """`attractor LINE` in this process."""
    return main(shlex.split(line))


def command(case) -> str:
    argv = case[1].split()
    return argv[0] if argv else "(none)"


def make_files(root: Path, files: dict, learned: dict) -> None:
    for name, content in files.items():
        path = root / name
        if callable(content):
            made = content(learned) if content.__name__ == "make" else content(path)
            if made is not None:
                path.write_text(made)
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


def snapshot(root: Path) -> dict[str, str]:
    """Every entry under root: a file's hash, a link's target, a folder or a pipe."""
    state = {}
    for path in sorted(root.rglob("*")):
        name = str(path.relative_to(root))
        if path.is_symlink():
            state[name] = "link:" + os.readlink(path)
        elif path.is_fifo():
            state[name] = "fifo"
        elif path.is_dir():
            state[name] = "dir"
        else:
            state[name] = hashlib.sha256(path.read_bytes()).hexdigest()
    return state


@pytest.mark.parametrize("case", CASES, ids=[case[0] for case in CASES])
def test_bad_input(case, workdir, learned, monkeypatch, capsys):
    _, argv, files, env, code, words = case
    make_files(workdir, files, learned)
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    before = snapshot(workdir)
    assert cli(argv) == code
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert "error" in lines[0] and words in lines[0], err
    assert snapshot(workdir) == before


def test_the_table_covers_every_command():
    counts = {}
    for case in CASES:
        counts[command(case)] = counts.get(command(case), 0) + 1
    assert {"fit", "rollout", "plot", "examples", "record", "replay", "bus", "bench"} <= set(counts)


# ---- what must work (the other side of the same checks) ---------------------------------


def test_negative_numbers_after_a_space(workdir, capsys):
    assert cli("rollout model.json --start -5,3 --dt 0.05 --steps 40 --out t.csv") == 0
    assert cli("rollout model.json --sta -5,-3 --dt 0.05 --steps 40 --out u.csv") == 0
    assert cli("rollout model.json --start '-5 -3' --dt .05 --steps 40 --out v.csv") == 0
    rows = (workdir / "t.csv").read_text().splitlines()
    assert rows[0] == "t,x1,x2,v1,v2" and len(rows) == 42
    assert [float(v) for v in rows[1].split(",")[1:3]] == [-5.0, 3.0]
    assert "wrote t.csv" in capsys.readouterr().out


def test_fit_with_a_negative_target(workdir, capsys):
    assert cli("fit demos.csv --out m.json --target -0.01,0.02 --k-max 2 --no-region --quiet") in (
        0,
        1,
    )
    out = capsys.readouterr().out
    assert "attractor [-0.01, 0.02]" in out


def test_fit_prints_each_attempt_once(workdir, capsys):
    assert cli("fit demos.csv --out m.json --k-max 2 --no-region") in (0, 1)
    captured = capsys.readouterr()
    attempts = [line for line in captured.err.splitlines() if line.startswith("K=")]
    assert attempts and not any(line.startswith("K=") for line in captured.out.splitlines())
    assert "attractor" in captured.out  # the stability report


def test_outputs_get_the_umask_mode(workdir, capsys):
    previous = os.umask(0o027)
    try:
        assert (
            cli("rollout model.json --start 1,1 --dt 0.1 --steps 3 --out t.csv --json s.json") == 0
        )
    finally:
        os.umask(previous)
    for name in ("t.csv", "s.json"):
        assert (workdir / name).stat().st_mode & 0o777 == 0o640
    assert not list(workdir.glob(".*tmp"))


def test_plot_writes_exactly_the_name_given(workdir, capsys):
    assert cli("plot model.json --out figure --demos demos.csv") == 0
    assert (workdir / "figure").read_bytes()[:4] == b"\x89PNG"
    assert not (workdir / "figure.png").exists()


def test_a_spreadsheet_byte_order_mark_is_read(workdir, capsys):
    text = (workdir / "demos.csv").read_bytes()
    (workdir / "bom.csv").write_bytes(b"\xef\xbb\xbf" + text)
    from shared.ds import load_demos

    assert len(load_demos(workdir / "bom.csv")) == 3


def test_record_force_replaces_only_when_asked(workdir, capsys):
    # Refused without --force (checked before the bus opens); with it the check passes.
    from shared.cli.paths import check_files

    with pytest.raises(ValueError, match="--force"):
        check_files(outputs={"--out": "log.mcap"}, keep=["--out"])
    assert check_files(outputs={"--out": "log.mcap"}, keep=["--out"], force=True)


# ---- real processes: no traceback, and signals --------------------------------------------


def attractor(*args, cwd, env=None):
    return subprocess.run(
        [sys.executable, "-m", "shared.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=60,
        env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin", **(env or {})},
    )


def test_no_traceback_in_a_real_process(workdir):
    (workdir / "list.json").write_text("[]")
    run = attractor("rollout", "list.json", "--start", "-1,2", "--dt", "0.1", "--steps", "3",
                    "--out", "t.csv", cwd=workdir)  # fmt: skip
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip() == "error: list.json: holds a JSON array, not an object (a model)"
    replay = attractor("replay", "log.mcap", cwd=workdir, env={"ATTRACTOR_LOG_LEVEL": "loud"})
    assert replay.returncode == 2 and "Traceback" not in replay.stderr
    assert len(replay.stderr.strip().splitlines()) == 1


def test_a_long_rollout_shows_progress_and_sigterm_leaves_no_temporary_file(workdir):
    before = snapshot(workdir)
    process = subprocess.Popen(
        [sys.executable, "-m", "shared.cli", "rollout", "model.json", "--start", "-5,3", "--dt",
         "0.01", "--steps", "100000000", "--out", "t.csv"],
        cwd=workdir,
        stderr=subprocess.PIPE,
        text=True,
        env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"},
    )  # fmt: skip
    watchdog = threading.Timer(90, process.kill)  # never hang the suite
    watchdog.start()
    try:
        line = process.stderr.readline()  # the first progress line
        assert line.startswith("step ") and "s left" in line, line
        process.send_signal(signal.SIGTERM)
        assert process.wait(timeout=30) == 130
    finally:
        watchdog.cancel()
        if process.poll() is None:
            process.kill()
            process.wait()
    time.sleep(0.05)
    assert snapshot(workdir) == before  # no t.csv, no .t.csv.*.tmp
