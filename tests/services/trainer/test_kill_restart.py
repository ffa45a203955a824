"""One data folder, one trainer: a second one refuses to start, naming the lock and its
holder; kill -9 of the trainer in mid-fit, with a job queued and requests arriving, then a
restart on the same folder that keeps every stored model byte for byte, fails the
interrupted job with the reason, runs the queued ones, and is not blocked by the dead
trainer's lock. One trainer for the module (a start costs seconds)."""

from __future__ import annotations

import itertools
import os
import signal
import sqlite3
import threading
import time

import httpx
import psutil
import pytest

from shared.ds import loads_model
from shared.launch.ports import free_port
from shared.registry.lock import LOCK_FILE
from tests.services.trainer.service import (
    Trainer,
    job_body,
    running_with_decisions,
    stored,
    upload,
    wait_for_job,
)
from tests.support.small_demos import demos_json, quick_options_json, slow_options_json, sshape


class ArrivingRequests:
    """Requests one after another from a thread of their own until stopped: reads, an
    upload, and up to `jobs` job submissions; every answer (or connection error) kept."""

    def __init__(self, url: str, dataset_id: str, jobs: int) -> None:
        self.url = url
        self.answers: list[tuple[str, int]] = []
        self.errors: list[str] = []
        self.accepted: list[str] = []  # the ids of the jobs answered 202
        self._jobs = jobs
        self._dataset_id = dataset_id
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="requests", daemon=True)

    def __enter__(self) -> ArrivingRequests:
        self._thread.start()
        return self

    def __exit__(self, *_exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=10)

    def wait(self, enough, what: str, timeout_s: float = 60) -> None:
        deadline = time.monotonic() + timeout_s
        while not enough():
            assert time.monotonic() < deadline, f"{what}: {self.answers[-5:]} {self.errors[-5:]}"
            time.sleep(0.02)

    def _requests(self):
        job = job_body(self._dataset_id, quick_options_json(), model_name="arrived")
        return itertools.cycle(
            [
                ("GET", "/v1/models", None),
                ("POST", "/v1/jobs", job),
                ("GET", "/v1/jobs", None),
                ("POST", "/v1/datasets", demos_json(sshape(3), name="arrived")),
                ("GET", "/v1/models/sshape/versions/1/artifact", None),
            ]
        )

    def _run(self) -> None:
        with httpx.Client(base_url=self.url, timeout=5) as http:
            for method, path, body in self._requests():
                if self._stop.is_set():
                    return
                if path == "/v1/jobs" and len(self.accepted) >= self._jobs:
                    continue
                try:
                    answer = http.request(method, path, json=body)
                except httpx.HTTPError as error:  # the trainer is gone (or not back yet)
                    self.errors.append(type(error).__name__)
                    time.sleep(0.02)
                    continue
                self.answers.append((f"{method} {path}", answer.status_code))
                if path == "/v1/jobs" and answer.status_code == 202:
                    self.accepted.append(answer.json()["id"])


def _open_files(process: psutil.Process) -> list[str]:
    return [f.path for f in process.open_files()]


@pytest.fixture(scope="module")
def trainer(module_procs, module_env, tmp_path_factory) -> Trainer:
    data = tmp_path_factory.mktemp("one-folder") / "data"
    return Trainer(module_procs, module_env, data, "--workers", "1").start()


def test_a_second_trainer_on_the_same_data_folder_refuses(trainer, module_procs, module_env):
    data = trainer.data_dir
    args = ["-m", "services.trainer", "--port", str(free_port()), "--data-dir", str(data)]
    t0 = time.monotonic()
    second = module_procs.spawn(args, module_env, "second")
    assert second.wait(60) == 1  # a failure at run time, not bad input
    refused_s = time.monotonic() - t0
    assert module_procs.log("second").strip() == (
        f"error: data folder {data} is in use by another trainer:"
        f" {data / LOCK_FILE} is locked by pid {trainer.proc.pid}"
    )
    # The first one is untouched: ready, and it still stores what it is sent.
    http = trainer.client()
    assert http.get("/readyz").status_code == 200
    assert upload(http)
    assert trainer.proc.poll() is None
    print(f"\nsecond trainer refused in {refused_s:.1f} s (exit 1, one line)")


def test_kill_9_while_jobs_queue_and_requests_arrive(trainer):
    http = trainer.client()
    dataset_id = upload(http)
    # Stored before: a version with its figure and an alias, and a model of another name.
    for body in (
        job_body(dataset_id, quick_options_json(), alias="prod", plot=True),
        job_body(dataset_id, quick_options_json(), model_name="other"),
    ):
        done = wait_for_job(http, http.post("/v1/jobs", json=body).json()["id"])
        assert done["status"] == "succeeded", done

    big = upload(http, 4)
    slow = http.post("/v1/jobs", json=job_body(big, slow_options_json())).json()
    wait_for_job(http, slow["id"], until=running_with_decisions)
    queued = http.post("/v1/jobs", json=job_body(dataset_id, quick_options_json())).json()
    assert queued["status"] == "queued"
    before = stored(http, trainer.data_dir)
    killed_pid = trainer.proc.pid
    workers = psutil.Process(killed_pid).children(recursive=True)
    assert workers, "the pool and its manager are child processes"
    lock = trainer.data_dir / LOCK_FILE
    holders = [p.pid for p in [psutil.Process(killed_pid), *workers] if str(lock) in _open_files(p)]
    # A child holding the lock would keep it past the trainer's death.
    assert holders == [killed_pid], holders

    with ArrivingRequests(trainer.url, dataset_id, jobs=1) as arriving:
        arriving.wait(lambda: len(arriving.accepted) >= 1 and len(arriving.answers) >= 8, "busy")
        os.kill(killed_pid, signal.SIGKILL)
        trainer.proc.wait(5)
        arriving.wait(lambda: arriving.errors, "a request after the kill finds no trainer")
    served = [answer for answer in arriving.answers if answer[1] >= 500]
    assert not served, f"5xx answers before the kill: {served}"

    # No fit outlives its trainer: the pool's workers and the manager end themselves.
    _, alive = psutil.wait_procs(workers, timeout=10)
    for leftover in alive:  # (ours: end them before failing)
        leftover.kill()
    assert not alive, [p.cmdline() for p in alive]
    with sqlite3.connect(trainer.data_dir / "registry.sqlite3") as db:
        assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    assert lock.read_text().strip() == str(killed_pid)  # stale: its holder is dead

    t0 = time.monotonic()
    http = trainer.start().client()  # the dead trainer's lock does not block it
    ready_s = time.monotonic() - t0
    assert lock.read_text().strip() == str(trainer.proc.pid)

    # The interrupted job is failed, with why, from the first answer on.
    failed = http.get(f"/v1/jobs/{slow['id']}").json()
    assert failed["status"] == "failed", failed
    assert "trainer stopped while this job was running" in failed["error"], failed
    assert failed["progress"]["decisions"], "the progress it had made is kept"
    # The queue resumes: the jobs queued before the kill, and those accepted while it
    # came, run after the restart (re-run, not failed).
    t1 = time.monotonic()
    waiting = [queued["id"], *arriving.accepted]
    for job_id in waiting:
        done = wait_for_job(http, job_id)
        assert done["status"] == "succeeded", (done, trainer.log()[-2000:])
    resumed_s = time.monotonic() - t1
    after = http.post("/v1/jobs", json=job_body(dataset_id, quick_options_json())).json()
    assert wait_for_job(http, after["id"])["status"] == "succeeded"
    statuses = {job["status"] for job in http.get("/v1/jobs").json()}
    assert statuses <= {"succeeded", "failed"}, statuses  # nothing left queued or running

    # Everything stored before the kill: still listed, the same records and bytes.
    now = stored(http, trainer.data_dir)
    for key, version in before["versions"].items():
        assert now["versions"][key] == version, key
        assert loads_model(version["artifact"]).dim == 2
    assert before["versions"]["sshape@1"]["plot"][:4] == b"\x89PNG"
    assert http.get("/v1/models/sshape/aliases/prod").json()["version"] == 1
    assert all(dataset in now["datasets"] for dataset in before["datasets"])
    assert before["files"].items() <= now["files"].items()
    print(
        f"\nkill -9: ready again in {ready_s:.1f} s (interrupted job failed on the first"
        f" answer); {len(waiting)} queued jobs done {resumed_s:.1f} s after that;"
        f" {len(arriving.answers)} answers before the kill, none 5xx; nothing lost"
    )
