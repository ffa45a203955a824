"""How a running fit reports back: events from the worker, folded into a JobProgress."""

from __future__ import annotations

from typing import Protocol

from shared.ds.report import Attempt
from shared.registry.records import Decision, JobProgress

LOG_LINES = 50


class JobCancelledError(Exception):
    """Raised inside a worker's fit when its job was cancelled: ends the fit there."""


class ProgressSink(Protocol):
    """The worker's end of a channel (picklable: it travels with the task)."""

    def put(self, job_id: str, event: dict) -> None: ...

    def cancelled(self, job_id: str) -> bool: ...


def attempt_event(attempt: Attempt) -> dict:
    fractions = [r["converged_fraction"] for r in attempt.regions]
    decision = Decision(
        k=attempt.k,
        restart=attempt.restart,
        far_field=attempt.background,
        passed=attempt.passed,
        failure=attempt.failure,
        converged_fraction=min(fractions) if fractions else None,
        seconds=attempt.seconds,
    )
    return {"attempt": decision.model_dump()}


def fold(progress: JobProgress, event: dict) -> JobProgress:
    """The progress after one event from the worker."""
    out = progress.model_copy(deep=True)
    if "step" in event:
        out.step = event["step"]
    if "pid" in event:
        out.worker_pid = event["pid"]
    if "line" in event:
        out.log = [*out.log, event["line"]][-LOG_LINES:]
    if "attempt" in event:
        decision = Decision.model_validate(event["attempt"])
        out.decisions.append(decision)
        out.k = decision.k
        out.step = f"Table III loop: K={decision.k} restart {decision.restart} checked"
    return out
