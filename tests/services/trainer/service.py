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
