"""The trainer as the tests run it: a real `python -m services.trainer` on a free port."""

from __future__ import annotations

import time
from pathlib import Path

import httpx

from shared.launch.ports import free_port
from shared.launch.supervisor import Supervisor


class Trainer:
    """One trainer process on a data directory; `restart()` keeps the directory."""

    def __init__(self, procs: Supervisor, env: dict[str, str], data_dir: Path, *flags: str) -> None:
        self.procs = procs
        self.env = env
        self.data_dir = data_dir
        self.flags = list(flags)
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc = None
        self.starts = 0

    def start(self, timeout_s: float = 60) -> Trainer:
        self.starts += 1
        args = [
            "-m",
            "services.trainer",
            "--port",
            str(self.port),
            "--data-dir",
            str(self.data_dir),
        ]
        self.proc = self.procs.spawn([*args, *self.flags], self.env, f"trainer{self.starts}")
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            assert self.proc.poll() is None, self.log()
            try:
                if httpx.get(f"{self.url}/readyz", timeout=1).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            time.sleep(0.1)
        raise AssertionError(f"trainer not ready in {timeout_s} s:\n{self.log()}")

    def log(self) -> str:
        return self.procs.log(f"trainer{self.starts}")

    def client(self, token: str | None = None) -> httpx.Client:
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        return httpx.Client(base_url=self.url, timeout=30, headers=headers)


def wait_for_job(client: httpx.Client, job_id: str, timeout_s: float = 120, until=None) -> dict:
    """Poll the job until it has finished (or `until(job)` holds); returns the last answer."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        job = client.get(f"/v1/jobs/{job_id}").json()
        if until(job) if until else job["status"] in ("succeeded", "failed", "cancelled"):
            return job
        time.sleep(0.1)
    raise AssertionError(f"job {job_id} still {job['status']} after {timeout_s} s: {job}")


def running_with_decisions(job: dict) -> bool:
    """`until` for wait_for_job: the fit has started and reported an attempt."""
    return job["status"] == "running" and len(job["progress"]["decisions"]) >= 1


def upload(client: httpx.Client, n_demos: int = 2) -> str:
    """Upload the first `n_demos` S-shape demonstrations; the dataset's id."""
    from tests.support.small_demos import demos_json, sshape

    answer = client.post("/v1/datasets", json=demos_json(sshape(n_demos)))
    assert answer.status_code in (200, 201), answer.text
    return answer.json()["id"]


def job_body(dataset_id: str, options: dict, **extra: object) -> dict:
    """A `POST /v1/jobs` body for the model `sshape`, without a figure unless asked."""
    body = {"dataset_id": dataset_id, "model_name": "sshape", "options": options, "plot": False}
    return {**body, **extra}


def train_sshape(client: httpx.Client, **job: object) -> tuple[dict, dict]:
    """Upload the small S-shape set and run one quick fit to its end: (dataset, job)."""
    from tests.support.small_demos import demos_json, quick_options_json, sshape

    dataset = client.post("/v1/datasets", json=demos_json(sshape())).json()
    body = {
        "dataset_id": dataset["id"],
        "model_name": "sshape",
        "options": quick_options_json(),
        "plot": False,
        **job,
    }
    return dataset, wait_for_job(client, client.post("/v1/jobs", json=body).json()["id"])


def stored(client: httpx.Client, data_dir: Path) -> dict:
    """What the trainer holds, as a user reads it back: the listings, every version's
    record, model file and figure, and the bytes of every file in the data folder's
    `datasets/` and `artifacts/` (hashed)."""
    import hashlib

    models = client.get("/v1/models").json()
    versions = {}
    for model in models:
        for record in client.get(f"/v1/models/{model['name']}/versions").json():
            path = f"/v1/models/{model['name']}/versions/{record['version']}"
            plot = client.get(f"{path}/plot.png")
            versions[f"{model['name']}@{record['version']}"] = {
                "record": record,
                "artifact": client.get(f"{path}/artifact").content,
                "plot": plot.content if plot.status_code == 200 else None,
            }
    files = {
        str(path.relative_to(data_dir)): hashlib.sha256(path.read_bytes()).hexdigest()
        for folder in ("datasets", "artifacts")
        for path in sorted((data_dir / folder).iterdir())
    }
    datasets = client.get("/v1/datasets").json()
    return {"models": models, "datasets": datasets, "versions": versions, "files": files}
