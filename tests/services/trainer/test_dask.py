"""The Dask executor: the trainer sends its fits to a real LocalCluster (a scheduler and a
worker process on this machine), which is how training scales past one machine."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from shared.launch.environment import REPO
from shared.launch.ports import free_port
from tests.services.trainer.service import Trainer, wait_for_job
from tests.support.small_demos import demos_json, quick_options_json, slow_options_json, sshape


@pytest.fixture
def cluster() -> Iterator[str]:
    from distributed import LocalCluster

    port = free_port()
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        scheduler_port=port,
        dashboard_address=None,
        env={"PYTHONPATH": str(REPO)},  # the worker imports shared.training
    ) as local:
        assert local.scheduler_address == f"tcp://127.0.0.1:{port}"
        yield f"dask://127.0.0.1:{port}"


def test_jobs_run_on_a_dask_cluster(procs, env, tmp_path, cluster):
    trainer = Trainer(procs, env, tmp_path / "data", "--executor", cluster).start()
    http = trainer.client()
    ready = http.get("/readyz").json()
    assert ready["ready"] and ready["executor"].startswith("Dask cluster at tcp://127.0.0.1")
    dataset = http.post("/v1/datasets", json=demos_json(sshape())).json()
    body = {
        "dataset_id": dataset["id"],
        "model_name": "sshape",
        "options": quick_options_json(),
        "plot": False,
    }
    job = wait_for_job(http, http.post("/v1/jobs", json=body).json()["id"])
    assert job["status"] == "succeeded" and job["version"] == 1, (job, trainer.log()[-3000:])
    assert job["progress"]["decisions"], "progress came back through the cluster's queue"
    assert (
        http.get("/v1/models/sshape/versions/1/artifact").json()["format"] == "attractor.stable-ds"
    )

    # Cancel reaches the Dask worker too: a long fit stops, and its model is never stored.
    slow = http.post("/v1/jobs", json={**body, "options": slow_options_json()}).json()
    wait_for_job(http, slow["id"], until=lambda j: len(j["progress"]["decisions"]) >= 1)
    assert http.delete(f"/v1/jobs/{slow['id']}").json()["status"] == "cancelled"
    after = wait_for_job(http, http.post("/v1/jobs", json=body).json()["id"], timeout_s=60)
    assert after["status"] == "succeeded" and after["version"] == 2, after
