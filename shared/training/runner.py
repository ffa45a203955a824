"""The job runner: queues fits on an executor, follows their progress, stores what they make.

The registry is the one record of every job: the runner marks a job running when its
worker reports in, writes its progress as it comes, and stores the version and ends the
job in one transaction. A cancelled job's result, should it still arrive, is dropped.
"""

from __future__ import annotations

import json
import logging
import threading
import uuid
from collections.abc import Callable
from concurrent.futures import BrokenExecutor, CancelledError, Executor, Future

from shared.registry.records import AliasInfo, JobInfo, JobProgress, VersionInfo
from shared.registry.store import (
    ConflictError,
    NotFoundError,
    Registry,
    RegistryError,
    StorageError,
)
from shared.training.executors import JobExecutor
from shared.training.job import FitOutcome, FitTask, run_fit
from shared.training.progress import JobCancelledError, fold

log = logging.getLogger(__name__)

Listener = Callable[[VersionInfo, AliasInfo | None], None]


class QueueFullError(Exception):
    def __init__(self, queued: int, retry_after_s: int) -> None:
        super().__init__(f"{queued} jobs are queued already; try again in {retry_after_s} s")
        self.retry_after_s = retry_after_s


class JobRunner:
    def __init__(
        self,
        registry: Registry,
        executor: JobExecutor,
        code_version: str,
        max_queued: int = 16,
        on_version: Listener | None = None,
    ) -> None:
        self.registry = registry
        self.executor = executor
        self.code_version = code_version
        self.max_queued = max_queued
        self.on_version = on_version
        self._futures: dict[str, Future] = {}
        self._progress: dict[str, JobProgress] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._warned: set[str] = set()  # jobs whose progress the data folder refused (once)
        self._drain = threading.Thread(target=self._follow, name="job-progress", daemon=True)

    def start(self) -> None:
        """Recover from the last run, then follow progress: call once, before serving."""
        for job_id in self.registry.fail_interrupted():
            log.warning("job %s was running when the trainer stopped: marked failed", job_id)
        for job in self.registry.list_jobs("queued"):
            log.info("job %s was queued when the trainer stopped: queued again", job.id)
            try:
                self._submit(job)
            except (OSError, RegistryError) as error:  # its dataset file is gone, say
                reason = f"could not be queued again after a restart: {error}"
                self.registry.finish_job(job.id, "failed", reason)
                log.warning("job %s %s", job.id, reason)
        self._drain.start()

    def close(self) -> None:
        self._stop.set()
        with self._lock:
            futures = dict(self._futures)
        for job_id, future in futures.items():
            future.cancel()
            self.executor.cancel(job_id)
        if self._drain.is_alive():
            self._drain.join(timeout=0.5)  # it wakes every 0.2 s; the exit deadline is 1.8 s

    @property
    def alive(self) -> bool:
        return self._drain.is_alive() and self.executor.alive()

    # -- requests ------------------------------------------------------------------------

    def submit(
        self,
        dataset_id: str,
        model_name: str,
        options: dict,
        targets: list[list[float]] | None = None,
        alias: str | None = None,
        plot: bool = True,
    ) -> JobInfo:
        queued = self.registry.count_jobs("queued")
        if queued >= self.max_queued:
            raise QueueFullError(queued, self._retry_after())
        job = self.registry.add_job(
            uuid.uuid4().hex[:16], dataset_id, model_name, options, targets, alias, plot
        )
        self._submit(job)
        return job

    def cancel(self, job_id: str) -> JobInfo:
        job = self.registry.get_job(job_id)
        if job.status not in ("queued", "running"):
            raise ConflictError(f"job {job_id} has already {job.status}")
        self.executor.cancel(job_id)  # a running fit stops at its next step
        with self._lock:
            future = self._futures.get(job_id)
        if future is not None:
            future.cancel()
        self.registry.finish_job(job_id, "cancelled", "cancelled on request")
        log.info("job %s cancelled", job_id)
        return self.registry.get_job(job_id)

    def _retry_after(self) -> int:
        """A guess at when a queue slot frees: one typical fit per worker's worth of jobs."""
        return max(1, round(5 * self.registry.count_jobs("queued") / self.executor.workers))

    # -- running -------------------------------------------------------------------------

    def _submit(self, job: JobInfo) -> None:
        task = FitTask(
            job_id=job.id,
            dataset=self.registry.dataset_content(job.dataset_id),
            options=job.options,
            targets=job.targets,
            plot=job.plot,
        )
        pool = self.executor.executor
        try:
            future = pool.submit(run_fit, task, self.executor.sink())
        except BrokenExecutor:  # a worker died (killed, out of memory): a fresh pool
            self.executor.renew(pool)
            pool = self.executor.executor
            future = pool.submit(run_fit, task, self.executor.sink())
        with self._lock:
            self._futures[job.id] = future
        future.add_done_callback(lambda done: self._finished(job.id, done, pool))

    def _follow(self) -> None:
        while not self._stop.is_set():
            try:
                item = self.executor.next_event(timeout_s=0.2)
            except Exception as error:  # the channel is gone: the service is stopping
                if not self._stop.is_set():
                    log.error("progress channel failed: %s", error)
                return
            self.registry.write_unwritten()  # job ends a full or read-only folder refused
            if item is None:
                continue
            try:
                self._record_progress(*item)
            except StorageError as problem:
                self._warn_once(item[0], problem)
            except Exception:  # one bad event must not stop the following of every job
                log.exception("progress event %r could not be recorded", item)

    def _warn_once(self, job_id: str, problem: StorageError) -> None:
        """One line per job whose progress is lost to a full or read-only data folder."""
        if job_id not in self._warned:
            self._warned.add(job_id)
            log.warning("job %s: its progress is not recorded: %s", job_id, problem)

    def _record_progress(self, job_id: str, event: dict) -> None:
        if event.get("step") == "started":
            self.registry.start_job(job_id)
            log.info("job %s running (worker pid %s)", job_id, event.get("pid"))
        with self._lock:
            progress = fold(self._progress.get(job_id, JobProgress()), event)
            self._progress[job_id] = progress
        self.registry.set_progress(job_id, progress)

    def _finished(self, job_id: str, future: Future, pool: Executor) -> None:
        with self._lock:
            self._futures.pop(job_id, None)
            progress = self._progress.pop(job_id, JobProgress())
        try:
            self.registry.set_progress(job_id, fold(progress, {"step": "finished"}))
        except StorageError as problem:  # the job's end is still recorded (in memory)
            self._warn_once(job_id, problem)
        self._warned.discard(job_id)
        try:
            outcome: FitOutcome = future.result()
        except Exception as error:
            if self._stop.is_set():
                return  # stopping: the next start re-queues or fails the job, saying why
            if isinstance(error, (CancelledError, JobCancelledError)):
                self.registry.finish_job(job_id, "cancelled", "cancelled on request")
                return
            if isinstance(error, BrokenExecutor):
                self.executor.renew(pool)
            reason = str(error).splitlines()[0] if str(error) else type(error).__name__
            if self.registry.finish_job(job_id, "failed", reason):
                log.warning("job %s failed: %s", job_id, reason)
            return
        if not outcome.passed:
            reason = f"no model passed every check: {outcome.failure}"
            self.registry.finish_job(job_id, "failed", reason)
            log.warning("job %s failed: %s", job_id, reason)
            return
        try:
            self.registry.start_job(job_id)  # in case the worker's first event has not come
            version, alias = self._store(job_id, outcome)
        except ConflictError:
            log.info("job %s ended after it was cancelled: its model is dropped", job_id)
            return
        except StorageError as error:  # a full or read-only data folder: named, no traceback
            reason = f"could not store the model: {error}"
            if self.registry.finish_job(job_id, "failed", reason):
                log.warning("job %s failed: %s", job_id, reason)
            return
        except Exception as error:
            log.exception("storing the model of job %s failed", job_id)
            self.registry.finish_job(job_id, "failed", f"could not store the model: {error}")
            return
        if self.on_version is not None:
            self.on_version(version, alias)

    def _store(self, job_id: str, outcome: FitOutcome) -> tuple[VersionInfo, AliasInfo | None]:
        job = self.registry.get_job(job_id)
        dataset = self.registry.get_dataset(job.dataset_id)
        model = json.loads(outcome.model_file)
        report = model["report"]
        meta = {
            "passed": report["passed"],
            "k": model["n_components"],
            "dim": model["dim"],
            "options": model["options"],
            "stability": report["stability"],
            "regions": report["regions"],
            "metrics": {
                "fit_seconds": report["seconds"],
                "attempts": len(report["attempts"]),
                "locally_stable": report["locally_stable"],
                "converged_fraction": report["converged_fraction"],
                "volume_ratio": report["volume_ratio"],
                "k_target": report.get("k_target"),
                "warning": report.get("warning"),
                "n_demos": dataset.n_demos,
            },
            "dataset_id": dataset.id,
            "dataset_hash": dataset.content_hash,
            "data_hash": model["data_hash"],
            "code_version": self.code_version,
            "job_id": job_id,
        }
        version = self.registry.add_version(
            job.model_name, outcome.model_file, outcome.plot, meta, job_id=job_id
        )
        log.info("job %s made %s version %d", job_id, version.name, version.version)
        alias = None
        if job.alias:
            try:
                alias = self.registry.set_alias(version.name, job.alias, version.version)
            except NotFoundError:  # deleted in between: nothing to alias
                alias = None
        return version, alias
