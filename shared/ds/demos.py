"""Demonstrations: time-stamped trajectories, their validation, and the CSV format.

CSV (DESIGN): a header `demo,t,x1,...,xd` with optional `v1,...,vd`; one row per sample.
Velocities are differentiated from positions when absent.
"""

from __future__ import annotations

import csv
import hashlib
import io
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MIN_SAMPLES = 10


class DemoError(ValueError):
    """A demonstration set that cannot be learned from; the message names the problem."""


@dataclass
class Demonstration:
    """One demonstrated trajectory: times t (n,), positions x (n, d), velocities v (n, d)."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray | None = None
    label: int | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        self.t = np.asarray(self.t, dtype=float).reshape(-1)
        self.x = np.asarray(self.x, dtype=float)
        if self.x.ndim == 1:
            self.x = self.x[:, None]
        if self.v is not None:
            self.v = np.asarray(self.v, dtype=float)
            if self.v.ndim == 1:
                self.v = self.v[:, None]

    @property
    def dim(self) -> int:
        return self.x.shape[1]

    @property
    def velocities(self) -> np.ndarray:
        """Given velocities, or central differences of the positions."""
        if self.v is not None:
            return self.v
        return np.gradient(self.x, self.t, axis=0)


def validate(demos: Sequence[Demonstration]) -> list[Demonstration]:
    """Check a demonstration set; raise DemoError naming the demonstration at fault."""
    if len(demos) == 0:
        raise DemoError("no demonstrations given")
    dim = demos[0].dim
    for i, demo in enumerate(demos):
        name = f"demonstration {i if demo.label is None else demo.label}"
        n = demo.x.shape[0]
        if n == 0:
            raise DemoError(f"{name} is empty")
        if n < MIN_SAMPLES:
            raise DemoError(f"{name} has {n} samples; at least {MIN_SAMPLES} are needed")
        if demo.dim != dim:
            raise DemoError(f"{name} has dimension {demo.dim}, the first has {dim}")
        if demo.t.shape[0] != n:
            raise DemoError(f"{name} has {demo.t.shape[0]} time stamps for {n} positions")
        if demo.v is not None and demo.v.shape != demo.x.shape:
            raise DemoError(f"{name} has velocities of shape {demo.v.shape}, not {demo.x.shape}")
        for what, values in (
            ("time stamps", demo.t),
            ("positions", demo.x),
            ("velocities", demo.v),
        ):
            if values is not None and not np.all(np.isfinite(values)):
                bad = int(np.argmax(~np.isfinite(values).reshape(n, -1).all(axis=1)))
                raise DemoError(f"{name} has a NaN or infinite value in its {what} (sample {bad})")
        steps = np.diff(demo.t)
        if np.any(steps <= 0):
            bad = int(np.argmax(steps <= 0)) + 1
            raise DemoError(f"{name} has non-increasing time stamps at sample {bad}")
    return list(demos)


def stack(demos: Sequence[Demonstration]) -> tuple[np.ndarray, np.ndarray]:
    """All positions and velocities of a set, as two (N, d) arrays."""
    X = np.concatenate([d.x for d in demos])
    V = np.concatenate([d.velocities for d in demos])
    return X, V


def subsample(demo: Demonstration, factor: int) -> Demonstration:
    """Every `factor`-th sample, the last one always kept (so the demonstration still ends
    where it ended)."""
    if factor < 1:
        raise ValueError(f"subsampling factor must be >= 1, got {factor}")
    idx = np.arange(0, len(demo.t), factor)
    if idx[-1] != len(demo.t) - 1:
        idx = np.append(idx, len(demo.t) - 1)
    v = None if demo.v is None else demo.v[idx]
    return Demonstration(t=demo.t[idx], x=demo.x[idx], v=v, label=demo.label)


def data_hash(demos: Sequence[Demonstration]) -> str:
    """A SHA-256 of the demonstrations, stored in the model file to tie it to its data."""
    digest = hashlib.sha256()
    for demo in demos:
        for array in (demo.t, demo.x, demo.velocities):
            digest.update(np.ascontiguousarray(array, dtype="<f8").tobytes())
    return digest.hexdigest()


def load_demos(path: str | Path) -> list[Demonstration]:
    """Read demonstrations from the DESIGN CSV format; DemoError on any malformed input."""
    path = Path(path)
    if not path.is_file():
        raise DemoError(f"{path}: no such file")
    with path.open(newline="") as handle:
        return read_demos_csv(handle.read(), source=str(path))


def read_demos_csv(text: str, source: str = "demos.csv") -> list[Demonstration]:
    """Demonstrations from the text of a DESIGN CSV file; messages start with `source`."""
    path = source
    rows = list(csv.reader(io.StringIO(text, newline="")))
    if not rows:
        raise DemoError(f"{path}: the file is empty")
    header = [name.strip() for name in rows[0]]
    pos_cols = _numbered_columns(header, "x", path)
    vel_cols = _numbered_columns(header, "v", path, required=False)
    if vel_cols and len(vel_cols) != len(pos_cols):
        raise DemoError(f"{path}: {len(pos_cols)} position columns but {len(vel_cols)} velocity")
    for name in ("demo", "t"):
        if name not in header:
            raise DemoError(f"{path}: the header has no '{name}' column (expected demo,t,x1,...)")
    demo_col, t_col = header.index("demo"), header.index("t")
    by_demo: dict[int, list[list[float]]] = {}
    for line_no, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise DemoError(
                f"{path}, line {line_no}: {len(row)} fields, the header has {len(header)}"
            )
        try:
            demo_id = int(row[demo_col])
            values = [float(row[c]) for c in [t_col, *pos_cols, *vel_cols]]
        except ValueError as error:
            raise DemoError(f"{path}, line {line_no}: not a number ({error})") from None
        by_demo.setdefault(demo_id, []).append(values)
    if not by_demo:
        raise DemoError(f"{path}: no samples after the header")
    demos = []
    d = len(pos_cols)
    for demo_id, samples in by_demo.items():
        array = np.array(samples)
        v = array[:, 1 + d :] if vel_cols else None
        demos.append(Demonstration(t=array[:, 0], x=array[:, 1 : 1 + d], v=v, label=demo_id))
    try:
        return validate(demos)
    except DemoError as error:
        raise DemoError(f"{path}: {error}") from None


def save_demos(path: str | Path, demos: Sequence[Demonstration], velocities: bool = True) -> None:
    """Write demonstrations in the DESIGN CSV format."""
    d = demos[0].dim
    header = ["demo", "t", *[f"x{i + 1}" for i in range(d)]]
    if velocities:
        header += [f"v{i + 1}" for i in range(d)]
    with Path(path).open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for i, demo in enumerate(demos):
            label = i if demo.label is None else demo.label
            columns = [demo.t[:, None], demo.x] + ([demo.velocities] if velocities else [])
            for row in np.hstack(columns):
                writer.writerow([label, *(repr(float(value)) for value in row)])


def _numbered_columns(
    header: list[str], prefix: str, path: str, required: bool = True
) -> list[int]:
    """Indices of columns prefix1..prefixd, in order; DemoError when they are not contiguous."""
    found = {}
    for index, name in enumerate(header):
        if name.startswith(prefix) and name[len(prefix) :].isdigit():
            found[int(name[len(prefix) :])] = index
    if not found:
        if required:
            raise DemoError(f"{path}: the header has no position columns x1..xd")
        return []
    expected = list(range(1, len(found) + 1))
    if sorted(found) != expected:
        raise DemoError(f"{path}: columns {prefix}1..{prefix}{len(found)} are not all present")
    return [found[i] for i in expected]
