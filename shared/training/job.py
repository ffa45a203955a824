"""The fit one job runs, in a worker process (or on a Dask worker on another machine).

Everything a task carries is plain data (the dataset's bytes, not a path), so that the
worker needs no access to the trainer's disk.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shared.ds.model import StableDS
from shared.ds.options import FitOptions
from shared.training.datasets import load_canonical
from shared.training.progress import JobCancelledError, ProgressSink, attempt_event


@dataclass
class FitTask:
    job_id: str
    dataset: bytes  # canonical JSON (datasets.canonical)
    options: dict  # FitOptions fields
    targets: list[list[float]] | None = None
    plot: bool = True


@dataclass
class FitOutcome:
    passed: bool
    model_file: bytes  # byte for byte what `attractor fit` writes
    plot: bytes | None
    failure: str | None
    worker_pid: int


def run_fit(task: FitTask, sink: ProgressSink) -> FitOutcome:
    """Fit the task's demonstrations, telling `sink` of each step; stops if cancelled."""

    def tell(event: dict) -> None:
        sink.put(task.job_id, event)
        if sink.cancelled(task.job_id):
            raise JobCancelledError(task.job_id)

    tell({"step": "started", "pid": os.getpid()})
    demos = load_canonical(task.dataset)
    targets = None if task.targets is None else np.asarray(task.targets, dtype=float)
    model = StableDS(FitOptions.from_dict(task.options)).fit(
        demos,
        targets=targets,
        progress=lambda line: tell({"line": line}),
        on_attempt=lambda attempt: tell(attempt_event(attempt)),
    )
    plot = None
    if task.plot and model.report.passed:
        tell({"step": "plotting"})
        plot = render_plot(model, demos)
    return FitOutcome(
        passed=model.report.passed,
        model_file=model.dumps().encode(),
        plot=plot,
        failure=model.report.failure,
        worker_pid=os.getpid(),
    )


def render_plot(model: StableDS, demos) -> bytes:
    from shared.ds.plot import plot_model  # matplotlib: only where a plot is drawn

    with tempfile.TemporaryDirectory() as folder:
        path = plot_model(model, Path(folder) / "plot.png", demos, title=f"K={model.n_components}")
        return path.read_bytes()
