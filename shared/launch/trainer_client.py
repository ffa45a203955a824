"""The trainer's REST API as the demo uses it: upload, train, wait, alias (httpx)."""

from __future__ import annotations

import time
from collections.abc import Sequence

import httpx

from shared.ds.demos import Demonstration


class TrainerError(RuntimeError):
    """The trainer refused a request or a job failed; the message says which and why."""


class TrainerClient:
    def __init__(self, base_url: str, timeout_s: float = 10.0, token: str | None = None) -> None:
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self.http = httpx.Client(base_url=base_url, timeout=timeout_s, headers=headers)

    def close(self) -> None:
        self.http.close()

    def __enter__(self) -> TrainerClient:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def _call(self, method: str, path: str, **kwargs) -> dict:
        try:
            response = self.http.request(method, path, **kwargs)
        except httpx.HTTPError as exc:
            raise TrainerError(f"{method} {path}: {exc}") from None
        if response.status_code >= 400:
            raise TrainerError(f"{method} {path}: {response.status_code} {response.text[:300]}")
        return response.json()

    def ready(self) -> bool:
        try:
            return self.http.get("/readyz").status_code == 200
        except httpx.HTTPError:
            return False

    def upload(self, name: str, demos: Sequence[Demonstration]) -> str:
        """POST /v1/datasets as JSON; the dataset's id."""
        body = {
            "name": name,
            "demos": [{"t": d.t.tolist(), "x": d.x.tolist()} for d in demos],
        }
        return self._call("POST", "/v1/datasets", json=body)["id"]

    def train(self, dataset_id: str, model_name: str, options: dict | None = None) -> str:
        """POST /v1/jobs; the job's id."""
        body = {"dataset_id": dataset_id, "model_name": model_name, "options": options or {}}
        return self._call("POST", "/v1/jobs", json=body)["id"]

    def wait_job(self, job_id: str, timeout_s: float = 120.0) -> dict:
        """Poll GET /v1/jobs/{id} until it succeeds; TrainerError if it fails or times out."""
        deadline = time.monotonic() + timeout_s
        while True:
            job = self._call("GET", f"/v1/jobs/{job_id}")
            if job["status"] == "succeeded":
                return job
            if job["status"] in ("failed", "cancelled"):
                raise TrainerError(f"job {job_id} {job['status']}: {job.get('error')}")
            if time.monotonic() > deadline:
                raise TrainerError(f"job {job_id} still {job['status']} after {timeout_s:.0f} s")
            time.sleep(0.2)

    def version(self, name: str, version: int) -> dict:
        return self._call("GET", f"/v1/models/{name}/versions/{version}")

    def set_alias(self, name: str, alias: str, version: int) -> dict:
        """PUT /v1/models/{name}/aliases/{alias}: the trainer announces a ModelEvent."""
        return self._call("PUT", f"/v1/models/{name}/aliases/{alias}", json={"version": version})
