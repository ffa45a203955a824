"""Jobs under pressure: a full queue, cancelling, a dead worker, SIGTERM and the token
(kill -9 of the trainer itself: test_faults.py)."""

from __future__ import annotations

import os
import signal
import time

import psutil
import pytest

from tests.services.trainer.service import (
    Trainer,
    job_body,
    running_with_decisions,
    upload,
    wait_for_job,
)
from tests.support.small_demos import demos_json, quick_options_json, slow_options_json, sshape


@pytest.fixture(scope="module")
def one_worker(module_procs, module_env, tmp_path_factory) -> Trainer:
    """One trainer with one worker and room for one queued job, shared by the tests below
    (each leaves every job finished; the last one stops it)."""
    data = tmp_path_factory.mktemp("one-worker") / "data"
    flags = ["--workers", "1", "--max-queued", "1"]
    trainer = Trainer(module_procs, module_env, data, *flags).start()
    trainer.dataset_id = upload(trainer.client(), 4)
    return trainer


def test_full_queue_and_cancel(one_worker):
    http, dataset_id = one_worker.client(), one_worker.dataset_id
    slow = http.post("/v1/jobs", json=job_body(dataset_id, slow_options_json())).json()
    wait_for_job(http, slow["id"], until=running_with_decisions)
    queued = http.post("/v1/jobs", json=job_body(dataset_id, quick_options_json()))
    assert queued.status_code == 202 and queued.json()["status"] == "queued"

    full = http.post("/v1/jobs", json=job_body(dataset_id, quick_options_json()))
    assert full.status_code == 429, full.text
    assert int(full.headers["Retry-After"]) >= 1 and "queued" in full.json()["detail"]

    cancelled = http.delete(f"/v1/jobs/{queued.json()['id']}")
    assert cancelled.status_code == 200 and cancelled.json()["status"] == "cancelled"
    stopped = http.delete(f"/v1/jobs/{slow['id']}")
    assert stopped.status_code == 200 and stopped.json()["status"] == "cancelled"
    assert http.delete(f"/v1/jobs/{slow['id']}").status_code == 409

    # The one worker is free again soon: the cancelled fit stopped at its next step.
    after = http.post("/v1/jobs", json=job_body(dataset_id, quick_options_json()))
    assert after.status_code == 202, after.text
    done = wait_for_job(http, after.json()["id"], timeout_s=60)
    assert done["status"] == "succeeded" and done["version"] == 1, done
    assert http.get(f"/v1/jobs/{slow['id']}").json()["status"] == "cancelled"
    assert [m["versions"] for m in http.get("/v1/models").json()] == [1]


def test_a_dead_worker_fails_its_job_and_the_pool_recovers(one_worker):
    http, dataset_id = one_worker.client(), one_worker.dataset_id
    slow = http.post("/v1/jobs", json=job_body(dataset_id, slow_options_json())).json()
    running = wait_for_job(http, slow["id"], until=running_with_decisions)
    worker = running["progress"]["worker_pid"]
    assert worker in [p.pid for p in _children(one_worker.proc.pid)]
    os.kill(worker, signal.SIGKILL)  # as the out-of-memory killer would
    failed = wait_for_job(http, slow["id"], timeout_s=30)
    assert failed["status"] == "failed" and "terminated abruptly" in failed["error"], failed
    quick = http.post("/v1/jobs", json=job_body(dataset_id, quick_options_json())).json()
    after = wait_for_job(http, quick["id"])
    assert after["status"] == "succeeded", (after, one_worker.log()[-2000:])
    assert after["progress"]["worker_pid"] != worker
    assert http.get("/readyz").status_code == 200


def test_sigterm_stops_within_two_seconds_while_a_job_runs(one_worker):
    http = one_worker.client()
    slow = http.post("/v1/jobs", json=job_body(one_worker.dataset_id, slow_options_json())).json()
    wait_for_job(http, slow["id"], until=running_with_decisions)
    workers = _children(one_worker.proc.pid)
    t0 = time.monotonic()
    os.kill(one_worker.proc.pid, signal.SIGTERM)
    one_worker.proc.wait(5)
    assert time.monotonic() - t0 < 2.5
    _, alive = psutil.wait_procs(workers, timeout=10)
    for leftover in alive:  # (ours: end them before failing)
        leftover.kill()
    assert not alive, [p.cmdline() for p in alive]


def test_token_is_required_on_mutating_endpoints(procs, env, tmp_path):
    env = {**env, "ATTRACTOR_TOKEN": "s3cret"}  # the flag's environment variable
    trainer = Trainer(procs, env, tmp_path / "data").start()
    anonymous, wrong, right = trainer.client(), trainer.client("guess"), trainer.client("s3cret")
    body = demos_json(sshape())
    for client in (anonymous, wrong):
        refused = client.post("/v1/datasets", json=body)
        assert refused.status_code == 401 and refused.headers["WWW-Authenticate"] == "Bearer"
        assert "bearer token" in refused.json()["detail"]
    assert anonymous.get("/v1/datasets").json() == []  # reading needs no token; nothing stored
    dataset_id = right.post("/v1/datasets", json=body).json()["id"]
    job = job_body(dataset_id, quick_options_json())
    assert anonymous.post("/v1/jobs", json=job).status_code == 401
    assert anonymous.get("/v1/jobs").json() == []
    done = wait_for_job(right, right.post("/v1/jobs", json=job).json()["id"])
    assert done["status"] == "succeeded", done
    for method, path, kwargs in [
        ("PUT", "/v1/models/sshape/aliases/production", {"json": {"version": 1}}),
        ("DELETE", "/v1/models/sshape/versions/1", {}),
        ("DELETE", f"/v1/jobs/{done['id']}", {}),
    ]:
        assert anonymous.request(method, path, **kwargs).status_code == 401, path
        assert wrong.request(method, path, **kwargs).status_code == 401, path
    assert anonymous.get("/v1/models/sshape/versions/1").status_code == 200  # not deleted
    assert right.put("/v1/models/sshape/aliases/production", json={"version": 1}).status_code == 200


def _children(pid: int) -> list[psutil.Process]:
    return psutil.Process(pid).children(recursive=True)
