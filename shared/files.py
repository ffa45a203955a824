"""Atomic files: a reader sees the old content or the new, never half of either.

`write_atomically(path, write)` calls `write(temporary)` on a temporary file beside `path`
(`.NAME.XXXX.tmp`, in the same folder so that the rename is atomic), gives it the mode a
plain `open()` would (0666 less the umask) unless told another, and renames it over `path`.
The temporary file is removed on every exit path, so a failed or interrupted write leaves
the old file as it was (a killed process leaves its temporary file, which
`shared.registry.files.remove_stale_temporaries` deletes). Missing folders are created.
`durable=True` also syncs the file and the folder to disk, so that the new content survives
a power cut.

A target that exists and is not a regular file (a pipe, a device, `/dev/stdout`) is written
in place: there is nothing to keep, and a rename would replace the device itself.

`write_bytes`, `write_text` and `write_json` are the usual contents. Every JSON output file
of `shared` and `services` is written through here (the commands through
`shared.cli.paths.write_json`, which adds NaN as null).
"""

from __future__ import annotations

import json
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

PathLike = str | os.PathLike[str]


def write_atomically(
    path: PathLike,
    write: Callable[[Path], Any],
    *,
    durable: bool = False,
    mode: int | None = None,
) -> None:
    """`write(temporary)` then rename it to `path`: a reader never sees half a file, and a
    failed or interrupted write leaves the old one. `mode`: the file's (default: the
    umask's); `durable`: fsync the file and its folder before returning."""
    path = Path(path)
    if _is_special(path):
        write(path)
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(handle)
    temporary = Path(name)
    try:
        os.chmod(temporary, plain_mode() if mode is None else mode)  # mkstemp makes 0600
        write(temporary)
        if durable:
            _sync(temporary)
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
    if durable:
        _sync(path.parent)  # the rename itself survives a power cut


def write_bytes(
    path: PathLike, data: bytes, *, durable: bool = False, mode: int | None = None
) -> None:
    write_atomically(
        path, lambda temporary: temporary.write_bytes(data), durable=durable, mode=mode
    )


def write_text(path: PathLike, text: str) -> None:
    write_atomically(path, lambda temporary: temporary.write_text(text, encoding="utf-8"))


def write_json(
    path: PathLike,
    data: Any,
    *,
    indent: int | None = 1,
    newline: bool = True,
    default: Callable[[Any], Any] | None = None,
) -> None:
    """`json.dumps(data, indent=indent, default=default)`, ended by a newline if `newline`
    (some files have none, and keep their bytes)."""
    text = json.dumps(data, indent=indent, default=default)
    write_text(path, text + "\n" if newline else text)


def plain_mode() -> int:
    """The mode a plain `open(path, "w")` gives a new file: 0666 less the umask."""
    return 0o666 & ~_umask()


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _is_special(path: Path) -> bool:
    try:
        return not stat.S_ISREG(path.stat().st_mode)  # a folder too: the write says so
    except (FileNotFoundError, NotADirectoryError):
        return False


def _sync(path: Path) -> None:
    handle = os.open(path, os.O_RDONLY)
    try:
        os.fsync(handle)
    finally:
        os.close(handle)
