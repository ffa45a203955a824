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
# Beyond this magnitude, squares and sums in EM overflow a float (1e308).
MAX_MAGNITUDE = 1e100
# Motion smaller than this share of the positions' magnitude is lost in rounding.
MIN_RELATIVE_EXTENT = 1e-12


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
    _check_motion(demos)
    return list(demos)


def _check_motion(demos: Sequence[Demonstration]) -> None:
    """Data a fit cannot work with in floating point: no motion, too large, too small, or a
    motion lost in its offset. (The fit divides by the extent and the median speed.)"""
    for i, demo in enumerate(demos):
        if np.all(demo.x == demo.x[0]):
            name = f"demonstration {i if demo.label is None else demo.label}"
            raise DemoError(f"{name} does not move: all its positions are equal")
    times = np.concatenate([d.t for d in demos])
    with np.errstate(all="ignore"):  # an overflow is reported below, as one line
        X, V = stack(demos)
    for what, values in (("time stamps", times), ("positions", X), ("velocities", V)):
        largest = float(np.max(np.abs(values))) if np.all(np.isfinite(values)) else np.inf
        if largest > MAX_MAGNITUDE:
            hint = " (time steps too short for the motion?)" if what == "velocities" else ""
            raise DemoError(
                f"the {what} reach {largest:.3g}, beyond {MAX_MAGNITUDE:.0e}: rescale the"
                f" data{hint}"
            )
    extent = float(np.max(np.ptp(X, axis=0)))
    magnitude = float(np.max(np.abs(X)))
    if extent == 0 or extent < MIN_RELATIVE_EXTENT * magnitude or extent < 1 / MAX_MAGNITUDE:
        raise DemoError(
            f"the positions span {extent:.3g} at a magnitude of {magnitude:.3g}: too little"
            " motion to learn from (subtract an offset, or rescale the data)"
        )
    speed = float(np.median(np.linalg.norm(V, axis=1)))
    if not speed > 0:
        raise DemoError("the median speed is 0: most samples do not move")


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


def trim_rest(demo: Demonstration, fraction: float, min_share: float = 0.0) -> Demonstration:
    """The demonstration from its first sample moving at `fraction` of its median speed on,
    if the samples before it are more than `min_share` of all; otherwise unchanged.

    A demonstration that starts at rest teaches the flow to stop where no attractor is:
    LASA JShape's demonstrations spend their first 34-45 of 501 samples below 10 % of the
    median speed, and the accurate fits that learn it stall just beyond the starts, so the
    region check rejects them and the loop keeps a coarser or less accurate fit. At least
    half the samples stay (half move at the median speed or faster).
    """
    speed = np.linalg.norm(demo.velocities, axis=1)
    first = int(np.argmax(speed >= fraction * np.median(speed)))
    if first <= min_share * len(speed):
        return demo
    # Velocities as they were at full length (a central difference at the new first sample).
    v = demo.velocities[first:]
    return Demonstration(t=demo.t[first:], x=demo.x[first:], v=v, label=demo.label)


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
    return read_demos_csv(_read_file(path), source=str(path))


def read_demos_csv(content: str | bytes, source: str = "demos.csv") -> list[Demonstration]:
    """Demonstrations from the content of a DESIGN CSV file; messages start with `source`."""
    path = source
    rows = _parse_rows(content, source)
    if not rows:
        raise DemoError(f"{path}: the file is empty")
    header = [name.strip() for name in rows[0]]
    _check_header(header, path)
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


def _read_file(path: Path) -> bytes:
    if path.is_dir():
        raise DemoError(f"{path}: is a folder, not a CSV file")
    if path.exists() and not path.is_file():
        raise DemoError(f"{path}: not a regular file (a pipe or a device)")
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise DemoError(f"{path}: no such file") from None
    except OSError as error:
        raise DemoError(f"{path}: {error.strerror}") from None


def _parse_rows(content: str | bytes, source: str) -> list[list[str]]:
    """The CSV's rows; a spreadsheet's UTF-8 byte-order mark is dropped."""
    if isinstance(content, bytes):
        try:
            content = content.decode("utf-8-sig")
        except UnicodeDecodeError as error:
            line = content[: error.start].count(b"\n") + 1
            raise DemoError(f"{source}, line {line}: not UTF-8 text ({error.reason})") from None
    try:
        return list(csv.reader(io.StringIO(content.removeprefix("\ufeff"), newline="")))
    except csv.Error as error:
        raise DemoError(f"{source}: not CSV ({error})") from None


def _check_header(header: list[str], path: str) -> None:
    if len(header) == 1:
        for name, separator in (("semicolons", ";"), ("tabs", "\t"), ("spaces", " ")):
            if separator in header[0].strip():
                raise DemoError(
                    f"{path}: the header is one column {header[0]!r}; the columns must be"
                    f" separated by commas, not {name}"
                )
    seen: set[str] = set()
    for name in header:
        if name in seen:
            raise DemoError(f"{path}: the header has the column {name!r} twice")
        seen.add(name)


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


def respace(demo: Demonstration, share: float) -> Demonstration:
    """The same number of samples, spaced evenly in a blend of time and path length:
    `share` 0 keeps the time stamps, 1 spaces the samples evenly along the path.

    Sampled in time, a demonstration spends few samples where it is fast (far from the
    target) and most where it is slow; EM then weighs the fast part little, and with noisy
    velocities it is learned from a handful of samples there. Positions and velocities are
    interpolated linearly; the first and last samples are kept.
    """
    if not 0 <= share <= 1:
        raise ValueError(f"share must be in [0, 1], got {share}")
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(demo.x, axis=0), axis=1))])
    span = demo.t[-1] - demo.t[0]
    if share == 0 or arc[-1] == 0 or span <= 0:
        return demo
    u = share * arc / arc[-1] + (1 - share) * (demo.t - demo.t[0]) / span
    t = np.interp(np.linspace(0.0, 1.0, len(demo.t)), u, demo.t)
    t[0], t[-1] = demo.t[0], demo.t[-1]
    v = demo.velocities

    def at(values: np.ndarray) -> np.ndarray:
        return np.stack([np.interp(t, demo.t, values[:, i]) for i in range(demo.dim)], axis=1)

    return Demonstration(t=t, x=at(demo.x), v=at(v), label=demo.label)
