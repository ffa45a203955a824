"""Where jobs run: a `concurrent.futures.Executor` and a channel for progress and cancel.

- `process` (default): a local process pool (spawn start method: Zenoh sessions must
  not be forked, DESIGN) sized to the cores; progress and cancel flags go through a
  multiprocessing manager. Pool workers and the manager end themselves when the trainer
  dies (even by SIGKILL), so no fit outlives its service; workers run niced, so that the
  API keeps answering while every core fits.
- `dask://HOST:PORT`: a Dask cluster through `distributed.Client.get_executor()`;
  progress through a `distributed.Queue`, cancel flags as `distributed.Event`s. This is
  how training scales past one machine; the workers need this project importable.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import queue
import threading
import time
import uuid
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing.managers import SyncManager
from typing import Any

log = logging.getLogger(__name__)


WORKER_NICENESS = 10  # fits yield the CPU to the API process: /healthz stays quick


def die_with_parent(parent_pid: int) -> None:
    """Initializer of the manager: end this process soon after its parent is gone."""

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def warm_up() -> int:
    """A pool's first task: load what a fit needs, so that the first job starts at once."""
    import shared.training.job  # noqa: F401 - numpy, scipy and the learning core

    return os.getpid()


def init_worker(parent_pid: int) -> None:
    """Initializer of a pool worker: a lower priority, and death with the trainer."""
    os.nice(WORKER_NICENESS)
    die_with_parent(parent_pid)


class JobExecutor:
    """An Executor with the trainer's end of the progress channel."""

    executor: Executor
    workers: int
    description: str

    def sink(self) -> Any:
        """The worker's end (a ProgressSink), sent along with each task."""
        raise NotImplementedError

    def next_event(self, timeout_s: float) -> tuple[str, dict] | None:
        """The next (job id, event) from any worker, or None after the timeout."""
        raise NotImplementedError

    def cancel(self, job_id: str) -> None:
        raise NotImplementedError

    def alive(self) -> bool:
        raise NotImplementedError

    def renew(self, broken: Executor) -> None:
        """Replace `broken` (a worker died) if it is still the one in use."""

    def close(self) -> None:
        raise NotImplementedError


@dataclass
class ManagedSink:
    queue: Any  # the manager's Queue proxy
    flags: Any  # the manager's dict proxy: job id -> cancelled

    def put(self, job_id: str, event: dict) -> None:
        self.queue.put((job_id, event))

    def cancelled(self, job_id: str) -> bool:
        return bool(self.flags.get(job_id, False))


class ProcessJobExecutor(JobExecutor):
    def __init__(self, workers: int | None = None) -> None:
        context = multiprocessing.get_context("spawn")
        self.workers = workers or os.cpu_count() or 1
        self._manager = SyncManager(ctx=context)
        self._manager.start(die_with_parent, (os.getpid(),))
        self._queue = self._manager.Queue()
        self._flags = self._manager.dict()
        self._renew_lock = threading.Lock()
        self.executor = self._pool()
        self.description = f"process pool of {self.workers} (spawn)"

    def _pool(self) -> ProcessPoolExecutor:
        context = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(
            self.workers, mp_context=context, initializer=init_worker, initargs=(os.getpid(),)
        )
        # Start every worker now (imports take seconds), not when the first jobs come.
        self._warming = [pool.submit(warm_up) for _ in range(self.workers)]
        return pool

    def renew(self, broken: Executor) -> None:
        with self._renew_lock:
            if self.executor is broken:  # once per breakage, however many jobs it failed
                log.warning("a pool worker died; starting a new pool")
                broken.shutdown(wait=False, cancel_futures=True)
                self.executor = self._pool()

    def sink(self) -> ManagedSink:
        return ManagedSink(self._queue, self._flags)

    def next_event(self, timeout_s: float) -> tuple[str, dict] | None:
        try:
            return self._queue.get(timeout=timeout_s)
        except queue.Empty:
            return None

    def cancel(self, job_id: str) -> None:
        self._flags[job_id] = True

    def alive(self) -> bool:
        """The manager answers and every worker has started (and imported the core)."""
        try:
            len(self._flags)  # a round trip to the manager
        except (OSError, EOFError):
            return False
        return all(f.done() and f.exception() is None for f in self._warming)

    def close(self) -> None:
        # Running fits are not waited for: they see their flag and stop, or die with us.
        self.executor.shutdown(wait=False, cancel_futures=True)
        self._manager.shutdown()


@dataclass
class DaskSink:
    name: str  # of the distributed.Queue; cancel events are named after it

    def put(self, job_id: str, event: dict) -> None:
        from distributed import Queue

        Queue(self.name).put((job_id, event))

    def cancelled(self, job_id: str) -> bool:
        from distributed import Event

        return Event(f"{self.name}-cancel-{job_id}").is_set()


class DaskJobExecutor(JobExecutor):
    def __init__(self, address: str, timeout_s: float = 10.0) -> None:
        from distributed import Client, Queue

        self.client = Client(address, timeout=timeout_s, set_as_default=False)
        self.executor = self.client.get_executor(pure=False)
        self._name = f"attractor-trainer-{uuid.uuid4().hex[:12]}"
        self._queue = Queue(self._name, client=self.client)
        self.workers = max(1, sum(w["nthreads"] for w in self._workers().values()))
        self.description = f"Dask cluster at {address} ({self.workers} threads)"

    def _workers(self) -> dict:
        return self.client.scheduler_info().get("workers", {})

    def sink(self) -> DaskSink:
        return DaskSink(self._name)

    def next_event(self, timeout_s: float) -> tuple[str, dict] | None:
        try:
            job_id, event = self._queue.get(timeout=timeout_s)
        except TimeoutError:
            return None
        return job_id, event

    def cancel(self, job_id: str) -> None:
        from distributed import Event

        Event(f"{self._name}-cancel-{job_id}", client=self.client).set()

    def alive(self) -> bool:
        return self.client.status == "running" and bool(self._workers())

    def close(self) -> None:
        self.executor.shutdown(wait=False)
        self.client.close()


def make_executor(spec: str, workers: int | None = None) -> JobExecutor:
    """`process` or `dask://HOST:PORT` (ValueError on anything else)."""
    if spec == "process":
        return ProcessJobExecutor(workers)
    if spec.startswith("dask://"):
        return DaskJobExecutor("tcp://" + spec.removeprefix("dask://"))
    raise ValueError(f"--executor must be 'process' or 'dask://HOST:PORT', not {spec!r}")
