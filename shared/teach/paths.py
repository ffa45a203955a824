"""Cartesian paths to teach: the demonstrations CSV format (demo,t,x1,x2,x3), world frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shared.ds.demos import DemoError, Demonstration, load_demos


def load_paths(path: str | Path) -> list[Demonstration]:
    """3-D paths from a CSV `demo,t,x1,x2,x3`; DemoError (one line) on anything else."""
    paths = load_demos(path)
    if paths[0].dim != 3:
        raise DemoError(f"{path}: paths are 3-D (x1,x2,x3 in metres), got {paths[0].dim}-D")
    return paths


def resample(demo: Demonstration, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The path at the control period: times 0, dt, ... up to its end (the end included,
    rounded up to a whole period), positions by linear interpolation."""
    t = demo.t - demo.t[0]
    n = int(np.ceil(t[-1] / dt - 1e-9)) + 1
    times = np.arange(n) * dt
    x = np.column_stack([np.interp(times, t, demo.x[:, i]) for i in range(demo.dim)])
    return times, x
