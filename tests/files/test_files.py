"""shared.files: a write replaces the whole file or leaves the old one, and cleans up."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from shared import files
from shared.launch.environment import REPO
from shared.registry.files import remove_stale_temporaries

DATA = {"name": "reach", "values": [1.5, 2, None], "nested": {"ok": True}}


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize(
    ("options", "dumps", "end"),
    [
        ({}, {"indent": 1}, "\n"),
        ({"newline": False}, {"indent": 1}, ""),
        ({"indent": 2, "newline": False}, {"indent": 2}, ""),
        ({"indent": None, "newline": False}, {}, ""),
        ({"default": str, "newline": False}, {"indent": 1, "default": str}, ""),
    ],
)
def test_write_json_is_json_dumps_with_those_options(tmp_path, options, dumps, end):
    data = {**DATA, "path": Path("a/b"), "nan": float("nan")}
    if "default" not in options:
        data.pop("path")
    target = tmp_path / "out.json"
    files.write_json(target, data, **options)
    assert target.read_bytes() == (json.dumps(data, **dumps) + end).encode()


def test_a_write_replaces_the_file_and_leaves_nothing_else(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    files.write_json(target, DATA)
    assert json.loads(target.read_text()) == DATA
    assert leftovers(tmp_path) == ["out.json"]


def test_the_file_gets_the_umask_mode_or_the_one_asked_for(tmp_path):
    previous = os.umask(0o027)
    try:
        files.write_text(tmp_path / "plain.json", "{}")
        files.write_bytes(tmp_path / "private.json", b"{}", mode=0o600)
    finally:
        os.umask(previous)
    assert stat.S_IMODE((tmp_path / "plain.json").stat().st_mode) == 0o640
    assert stat.S_IMODE((tmp_path / "private.json").stat().st_mode) == 0o600


def test_a_failed_write_leaves_the_old_file_and_removes_the_temporary(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")

    def write(temporary: Path) -> None:
        temporary.write_text('{"half": ')
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        files.write_atomically(target, write)
    assert target.read_text() == "old"
    assert leftovers(tmp_path) == ["out.json"]


def test_an_unserialisable_value_leaves_the_old_file(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    with pytest.raises(TypeError):
        files.write_json(target, {"x": object()})
    assert target.read_text() == "old"
    assert leftovers(tmp_path) == ["out.json"]


def test_a_failed_rename_removes_the_temporary(tmp_path, monkeypatch):
    target = tmp_path / "out.json"
    target.write_text("old")

    def refuse(source, destination):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(files.os, "replace", refuse)
    with pytest.raises(PermissionError):
        files.write_json(target, DATA)
    assert target.read_text() == "old"
    assert leftovers(tmp_path) == ["out.json"]


def test_a_process_killed_mid_write_leaves_the_old_file(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    code = (
        "import os, sys; from shared import files\n"
        "def write(temporary):\n"
        "    temporary.write_text('{\"half\": ')\n"
        "    os._exit(9)  # no finally, no cleanup: as a kill -9 or a power cut\n"
        "files.write_atomically(sys.argv[1], write)\n"
    )
    run = subprocess.run([sys.executable, "-c", code, str(target)], cwd=REPO, check=False)
    assert run.returncode == 9
    assert target.read_text() == "old"
    stale = [name for name in leftovers(tmp_path) if name != "out.json"]
    assert len(stale) == 1 and stale[0].startswith(".out.json.") and stale[0].endswith(".tmp")
    assert remove_stale_temporaries(tmp_path) == 1  # what the registry does when it opens
    assert leftovers(tmp_path) == ["out.json"]


def test_missing_folders_are_created(tmp_path):
    target = tmp_path / "a" / "b" / "out.json"
    files.write_json(target, DATA)
    assert json.loads(target.read_text()) == DATA


def test_a_file_in_place_of_the_folder_is_an_error_and_writes_nothing(tmp_path):
    (tmp_path / "a").write_text("a file")
    with pytest.raises(OSError) as error:
        files.write_json(tmp_path / "a" / "out.json", DATA)
    assert isinstance(error.value, FileExistsError | NotADirectoryError)
    assert leftovers(tmp_path) == ["a"]
    assert (tmp_path / "a").read_text() == "a file"


def test_a_folder_in_place_of_the_file_is_an_error_and_stays(tmp_path):
    (tmp_path / "out.json").mkdir()
    with pytest.raises(IsADirectoryError):
        files.write_json(tmp_path / "out.json", DATA)
    assert (tmp_path / "out.json").is_dir()
    assert leftovers(tmp_path) == ["out.json"]


def test_a_pipe_is_written_in_place_not_replaced(tmp_path):
    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    received: list[str] = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()))
    reader.start()
    files.write_json(fifo, DATA)
    reader.join(10)
    assert received == [json.dumps(DATA, indent=1) + "\n"]
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    assert leftovers(tmp_path) == ["out.json"]


def test_durable_syncs_the_file_and_the_folder(tmp_path, monkeypatch):
    synced: list[int] = []
    real_fsync = os.fsync
    monkeypatch.setattr(files.os, "fsync", lambda fd: synced.append(fd) or real_fsync(fd))
    files.write_bytes(tmp_path / "out.json", b"{}")
    assert synced == []
    files.write_bytes(tmp_path / "out.json", b"[]", durable=True)
    assert len(synced) == 2
    assert (tmp_path / "out.json").read_bytes() == b"[]"
