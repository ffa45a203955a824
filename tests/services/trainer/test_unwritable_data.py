"""The data folder made read-only, or its disk full, while a job runs and another waits:
no 5xx, every refusal names the folder and the reason, the jobs end `failed` or
`cancelled` (not left running), nothing stored changes, and once the folder takes writes
again the trainer stores models without a restart.

One trainer for the module, its data folder on a small disk of its own (a tmpfs): the
disk-full case needs it, and the read-only one runs there too (a read-only bind mount).
"""

from __future__ import annotations

import signal
import sqlite3
import time
from pathlib import Path

import pytest

from tests.services.trainer.service import (
    Trainer,
    job_body,
    running_with_decisions,
    stored,
    upload,
    wait_for_job,
)
from tests.support.filesystems import fill, read_only, small_disk
from tests.support.small_demos import demos_json, quick_options_json, slow_options_json, sshape

DISK_KIB = 64 * 1024  # room for the registry's WAL (checkpointed at 4 MB) and a few models


@pytest.fixture(scope="module")
def trainer(module_procs, module_env, tmp_path_factory):
    disk = tmp_path_factory.mktemp("small-disk")
    with small_disk(disk, DISK_KIB):
        trainer = Trainer(module_procs, module_env, disk / "data", "--workers", "1").start()
        http = trainer.client()
        trainer.dataset_id = upload(http)
        body = job_body(trainer.dataset_id, quick_options_json(), alias="prod")
        assert wait_for_job(http, http.post("/v1/jobs", json=body).json()["id"])["version"] == 1
        yield trainer
        trainer.proc.stop(signal.SIGTERM)  # before the disk goes


def _busy(trainer: Trainer) -> tuple[dict, dict]:
    """A slow fit running (it has reported) and a quick one queued behind it."""
    http = trainer.client()
    slow = http.post("/v1/jobs", json=job_body(trainer.dataset_id, slow_options_json())).json()
    wait_for_job(http, slow["id"], until=running_with_decisions)
    waiting = http.post("/v1/jobs", json=job_body(trainer.dataset_id, quick_options_json()))
    assert waiting.json()["status"] == "queued", waiting.text
    return slow, waiting.json()


def _refused(answer, problem: str) -> None:
    assert answer.status_code == 409, (answer.status_code, answer.text)
    assert answer.json()["detail"] == f"{problem}; nothing was changed"


def _ends_run_under_the_fault(trainer: Trainer, slow: dict, waiting: dict, problem: str) -> dict:
    """Cancel the slow fit: the waiting one then runs, and fails to store its model."""
    http = trainer.client()
    cancelled = http.delete(f"/v1/jobs/{slow['id']}")
    assert cancelled.status_code == 200 and cancelled.json()["status"] == "cancelled"
    failed = wait_for_job(http, waiting["id"], timeout_s=60)
    assert failed["status"] == "failed", failed
    assert failed["error"] == f"could not store the model: {problem}", failed
    assert failed["version"] is None
    return failed


def _still_works(trainer: Trainer) -> None:
    http = trainer.client()
    after = http.post("/v1/jobs", json=job_body(trainer.dataset_id, quick_options_json()))
    done = wait_for_job(http, after.json()["id"])
    assert done["status"] == "succeeded", (done, trainer.log()[-2000:])
    assert "Traceback" not in trainer.log()


def test_data_folder_made_read_only_during_a_job(trainer):
    http, data = trainer.client(), trainer.data_dir
    slow, waiting = _busy(trainer)
    before = stored(http, data)
    problem = f"data folder {data} is not writable: read-only file system"
    t0 = time.monotonic()
    with read_only(data):
        upload_answer = http.post("/v1/datasets", json=demos_json(sshape(3), name="more"))
        refused_s = time.monotonic() - t0
        _refused(upload_answer, problem)
        failed = _ends_run_under_the_fault(trainer, slow, waiting, problem)
        assert stored(http, data) == before
    _still_works(trainer)
    assert http.get(f"/v1/jobs/{failed['id']}").json()["status"] == "failed"
    print(f"\nread-only: refused in {refused_s * 1000:.0f} ms; job failed with the reason")


def _written_status(data: Path, job_id: str) -> str:
    with sqlite3.connect(f"file:{data / 'registry.sqlite3'}?mode=ro", uri=True) as db:
        return db.execute("SELECT status FROM jobs WHERE id = ?", (job_id,)).fetchone()[0]


def test_disk_full_during_a_job(trainer):
    http, data = trainer.client(), trainer.data_dir
    slow, waiting = _busy(trainer)
    before = stored(http, data)
    problem = f"data folder {data} is not writable: no space left on device"
    filler = fill(data.parent)
    try:
        t0 = time.monotonic()
        upload_answer = http.post("/v1/datasets", json=demos_json(sshape(3), name="more"))
        refused_s = time.monotonic() - t0
        _refused(upload_answer, problem)
        _refused(
            http.post("/v1/jobs", json=job_body(trainer.dataset_id, quick_options_json())), problem
        )
        _refused(http.put("/v1/models/sshape/aliases/next", json={"version": 1}), problem)
        failed = _ends_run_under_the_fault(trainer, slow, waiting, problem)
        # Shown though not yet written: the disk has no room for it.
        assert _written_status(data, failed["id"]) in ("queued", "running")
        assert stored(http, data) == before
    finally:
        filler.unlink()
    # With room again, the kept job ends are written, and models are stored again.
    deadline = time.monotonic() + 30
    while _written_status(data, failed["id"]) != "failed":
        assert time.monotonic() < deadline, "the job's end was not written once room came"
        time.sleep(0.1)
    assert _written_status(data, slow["id"]) == "cancelled"
    _still_works(trainer)
    print(f"\ndisk full: refused in {refused_s * 1000:.0f} ms; job failed with the reason")
