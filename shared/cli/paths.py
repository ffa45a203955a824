"""Every command's files, checked before any work and written so that nothing is lost.

A handler first calls `check_files(inputs={...}, outputs={...})` with each path under the
flag that named it. That refuses, with one line naming the flags (UsageError, exit 2):
an input that is missing, a folder or not a regular file (a FIFO); an output that names an
input or another output (also through a symlink or a hard link); an output that is a
folder or a device; an existing file listed in `keep` (a recording) unless `force`; and an
output whose folder cannot be created or written. Folders are created only when an output
is written, by `shared.files.write_atomically`, which writes a temporary file beside the
target, gives it the mode a plain `open()` would (the umask's), and renames it over the
target; the temporary file is removed on every exit path, so a failure leaves the old file
untouched. `write_json` here is the commands' JSON: NaN and infinity as null.
"""

from __future__ import annotations

import json
import math
import os
import stat
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from shared.files import write_text

PathLike = str | os.PathLike[str]
MAX_NAME_BYTES = 255  # Linux, macOS; the temporary file's name adds a prefix and suffix


class UsageError(ValueError):
    """A command line that cannot be run; the message names the flag and the problem."""


def check_files(
    inputs: Mapping[str, PathLike | None] | None = None,
    outputs: Mapping[str, PathLike | None] | None = None,
    *,
    keep: Iterable[str] = (),
    force: bool = False,
) -> dict[str, Path]:
    """Each given path (None: flag not given) as a Path, under its flag; UsageError if any
    input is unreadable or any output would destroy a file or cannot be written.

    `keep` names output flags whose existing file is only replaced with `force`.
    """
    inputs = {flag: Path(p) for flag, p in (inputs or {}).items() if p is not None}
    for flag, given in (outputs or {}).items():
        if given is not None and str(given).endswith(os.sep):  # Path() would drop the slash
            raise UsageError(f"{flag} {given}: names a folder, not a file")
    outputs = {flag: Path(p) for flag, p in (outputs or {}).items() if p is not None}
    for flag, path in inputs.items():
        _check_input(flag, path)
    seen: dict[str, tuple[str, Path]] = {}  # identity -> (flag, path) of inputs, then outputs
    for flag, path in inputs.items():
        seen.setdefault(_identity(path), (flag, path))
    keep = set(keep)
    for flag, path in outputs.items():
        other = seen.get(_identity(path))
        if other is not None:
            verb = "would overwrite" if other[0] in inputs else "is the same file as"
            raise UsageError(f"{flag} {path} {verb} {other[0]} {other[1]}")
        seen[_identity(path)] = (flag, path)
        _check_output(flag, path, replace=force or flag not in keep)
    return {**inputs, **outputs}


def check_folder(flag: str, folder: PathLike) -> Path:
    """An output folder (many files go there): a folder, or creatable, and writable."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{_label(flag, folder)}: is a file, not a folder")
    _check_writable(_label(flag, folder), folder)
    return folder


def check_recording(flag: str, path: PathLike) -> Path:
    """An input that must be an MCAP recording (checked as an input first): refused when
    empty, without MCAP's magic, or damaged so that no message can be read. A read costs
    little before any work: bus logs are small."""
    import logging

    from shared.bus.mcap_log import LogReader, is_mcap

    path = check_files({flag: path})[flag]
    where = _label(flag, path)
    if path.stat().st_size == 0:
        raise UsageError(f"{where}: empty, not an MCAP file")
    if not is_mcap(path):
        raise UsageError(f"{where}: not an MCAP file (it does not start with MCAP's magic)")
    reader = LogReader(path)
    logging.disable(logging.WARNING)  # the reader's own warning would repeat our one line
    try:
        empty = not any(True for _ in reader.messages())
    finally:
        logging.disable(logging.NOTSET)
    if empty and reader.report.damaged:
        raise UsageError(f"{where}: damaged, no message could be read ({reader.report.error})")
    return path


def _label(flag: str, path: Path) -> str:
    return f"{flag} {path}" if flag.startswith("-") else str(path)


def _check_input(flag: str, path: Path) -> None:
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise UsageError(f"{_label(flag, path)}: no such file") from None
    except OSError as error:
        raise UsageError(f"{_label(flag, path)}: {error.strerror}") from None
    if stat.S_ISDIR(mode):
        raise UsageError(f"{_label(flag, path)}: is a folder, not a file")
    if not stat.S_ISREG(mode):
        raise UsageError(f"{_label(flag, path)}: not a regular file (a pipe or a device)")
    if not os.access(path, os.R_OK):
        raise UsageError(f"{_label(flag, path)}: not readable (permission denied)")


def _check_output(flag: str, path: Path, *, replace: bool) -> None:
    where = _label(flag, path)
    if path.name in ("", ".", ".."):
        raise UsageError(f"{where}: names a folder, not a file")
    if len(os.fsencode(path.name)) > MAX_NAME_BYTES - len(".tmp") - 10:
        raise UsageError(f"{where}: the file name is too long")
    if path.exists() or path.is_symlink():
        if path.is_dir():
            raise UsageError(f"{where}: is a folder, not a file")
        if not path.is_file():
            raise UsageError(f"{where}: not a regular file (a pipe or a device)")
        if not replace:
            raise UsageError(f"{where}: exists; give --force to replace it")
    _check_writable(where, path.parent)


def _check_writable(where: str, folder: Path) -> None:
    """Files can be written in `folder`, or it can be created (its nearest existing
    parent is a folder this process may write)."""
    nearest = _nearest_existing(folder)
    if not nearest.is_dir():
        raise UsageError(f"{where}: {nearest} is a file, not a folder")
    if nearest == folder.absolute():
        _probe_writable(where, nearest)
    elif not os.access(nearest, os.W_OK | os.X_OK):
        raise UsageError(f"{where}: cannot create its folder in {nearest} (permission denied)")


def _nearest_existing(folder: Path) -> Path:
    folder = folder.absolute()
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    return folder


def _probe_writable(where: str, folder: Path) -> None:
    # A real file, not os.access: a read-only file system and ACLs only show on writing.
    try:
        handle, probe = tempfile.mkstemp(dir=folder, prefix=".attractor-probe-")
    except OSError as error:
        raise UsageError(f"{where}: cannot write in {folder} ({error.strerror})") from None
    os.close(handle)
    os.remove(probe)


def _identity(path: Path) -> str:
    """The same string for two names of one file (symlink, hard link, `a/../b`)."""
    try:
        info = path.stat()
        return f"inode:{info.st_dev}:{info.st_ino}"
    except OSError:
        return f"path:{path.resolve()}"


def write_json(path: PathLike, data: Any) -> None:
    """JSON with NaN and infinity written as null (JSON has no such numbers), numpy values
    and Paths as plain ones, indent 1 and a final newline; atomically (`shared.files`)."""
    text = json.dumps(_finite(data), indent=1, default=_plain, allow_nan=False)
    write_text(path, text + "\n")


def _plain(value: Any) -> Any:
    # numpy scalars and arrays, Paths
    if hasattr(value, "tolist"):
        return _finite(value.tolist())
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return _finite(float(value))


def _finite(data: Any) -> Any:
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, Mapping):
        return {key: _finite(value) for key, value in data.items()}
    if isinstance(data, list | tuple):
        return [_finite(value) for value in data]
    return data
