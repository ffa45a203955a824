"""The whole life cycle over real HTTP and a real bus: upload, train, version, alias, event,
fetch through the queryable; then a restart that keeps everything."""

from __future__ import annotations

import json
import signal

from shared.bus.messages import ModelEvent
from shared.distribution import fetch_model, fetch_model_bytes, fetch_served
from shared.ds import fit, loads_model
from tests.services.trainer.service import Trainer, wait_for_job
from tests.support.small_demos import (
    demos_csv,
    demos_json,
    quick_options,
    quick_options_json,
    sshape,
)


def _without_times(value):
    """A model file's content without the fit's timings (the one part that varies)."""
    if isinstance(value, dict):
        return {k: _without_times(v) for k, v in value.items() if k != "seconds"}
    if isinstance(value, list):
        return [_without_times(v) for v in value]
    return value


def _events(inbox, count: int) -> list[ModelEvent]:
    out = []
    while len(out) < count:
        event = inbox.get(timeout=10)
        assert event is not None, f"only {len(out)} of {count} events arrived: {out}"
        out.append(event)
    return out


def test_life_cycle_and_restart(procs, env, hub, bus, tmp_path):
    trainer = Trainer(procs, env, tmp_path / "data").start()
    http = trainer.client()
    events = bus.inbox(bus.keys.model_events("sshape"))

    # Upload: JSON, then the same demonstrations as CSV: the same content, the same dataset.
    first = http.post("/v1/datasets", json=demos_json(sshape()))
    assert first.status_code == 201, first.text
    dataset = first.json()
    assert (dataset["n_demos"], dataset["dim"], dataset["n_samples"]) == (2, 2, 500)
    again = http.post(
        "/v1/datasets?name=sshape-csv",
        content=demos_csv(sshape()),
        headers={"Content-Type": "text/csv"},
    )
    assert again.status_code == 200 and again.json()["id"] == dataset["id"], again.text
    assert [d["id"] for d in http.get("/v1/datasets").json()] == [dataset["id"]]

    # Train with an alias: 202 at once, then progress, then the version.
    body = {
        "dataset_id": dataset["id"],
        "model_name": "sshape",
        "options": quick_options_json(),
        "alias": "production",
    }
    accepted = http.post("/v1/jobs", json=body)
    assert accepted.status_code == 202, accepted.text
    job = wait_for_job(http, accepted.json()["id"])
    assert job["status"] == "succeeded", job
    assert job["version"] == 1 and job["model_name"] == "sshape"
    decisions = job["progress"]["decisions"]
    assert decisions and decisions[-1]["k"] == job["progress"]["k"]
    assert any("chose K=" in line for line in job["progress"]["log"])

    version = http.get("/v1/models/sshape/versions/1").json()
    assert version["passed"] and version["aliases"] == ["production"]
    assert (
        version["dataset_id"] == dataset["id"]
        and version["options"]["k_max"] == quick_options().k_max
    )
    assert version["regions"] and version["stability"][0]["locally_stable"]
    assert version["code_version"].startswith("attractor")
    artifact = http.get("/v1/models/sshape/versions/1/artifact")
    assert artifact.headers["content-type"] == "application/json"
    model = loads_model(artifact.content)
    assert model.report.k == version["k"] == json.loads(artifact.content)["n_components"]
    # The same file `attractor fit` writes: the service's fit is the learning core's.
    local = fit(sshape(), quick_options())
    assert artifact.content.decode() != local.dumps()  # (the timings differ, nothing else)
    assert _without_times(json.loads(artifact.content)) == _without_times(local.to_dict())
    assert http.get("/v1/models/sshape/versions/1/plot.png").content[:8] == b"\x89PNG\r\n\x1a\n"

    # The bus: published, then aliased; the queryable answers with the artifact itself.
    published, aliased = _events(events, 2)
    assert (published.event, published.version) == ("published", 1)
    assert (aliased.event, aliased.alias, aliased.version) == ("aliased", "production", 1)
    assert fetch_model_bytes(bus, "sshape", "production", timeout_s=10) == artifact.content
    assert fetch_model_bytes(bus, "sshape", 1) == artifact.content
    assert fetch_model(bus, "sshape", "latest").n_components == model.n_components

    # The alias moves; an aliased version cannot be deleted.
    # A fit that passes no check fails its job, with the reason, and makes no version.
    # The target in the middle of the S, where the demonstrations pass through it.
    hopeless = {**body, "alias": None, "targets": [[20.0, 20.0]], "plot": False}
    failed = wait_for_job(http, http.post("/v1/jobs", json=hopeless).json()["id"])
    assert failed["status"] == "failed" and failed["version"] is None, failed
    assert failed["error"].startswith("no model passed every check: attractor 0")

    # A second version, with the target given (near where the demonstrations end).
    second = {**body, "alias": None, "targets": [[-0.1, 0.02]], "plot": False}
    job2 = wait_for_job(http, http.post("/v1/jobs", json=second).json()["id"])
    assert job2["version"] == 2 and job2["targets"] == [[-0.1, 0.02]], job2
    attractors = http.get("/v1/models/sshape/versions/2/artifact").json()["attractors"]
    assert attractors == [[-0.1, 0.02]]
    no_plot = http.get("/v1/models/sshape/versions/2/plot.png")
    assert no_plot.status_code == 404 and "has no plot" in no_plot.json()["detail"]
    assert _events(events, 1)[0].event == "published"
    assert http.delete("/v1/models/sshape/versions/1").status_code == 409
    moved = http.put("/v1/models/sshape/aliases/production", json={"version": 2})
    assert moved.status_code == 200 and moved.json()["version"] == 2
    assert _events(events, 1)[0].alias == "production"
    assert http.get("/v1/models/sshape/aliases/production").json()["version"] == 2
    assert http.delete("/v1/models/sshape/versions/1").status_code == 204
    assert _events(events, 1)[0].event == "deleted"
    assert [v["version"] for v in http.get("/v1/models/sshape/versions").json()] == [2]
    v2 = http.get("/v1/models/sshape/versions/2/artifact").content

    # Restart (SIGTERM, then the same data directory): everything is still there.
    assert trainer.proc.stop(signal.SIGTERM) < 2.5
    trainer.start()
    http = trainer.client()
    assert [d["id"] for d in http.get("/v1/datasets").json()] == [dataset["id"]]
    assert http.get("/v1/models").json() == [
        {"name": "sshape", "versions": 1, "latest": 2, "aliases": {"production": 2}}
    ]
    assert http.get("/v1/models/sshape/versions/2/artifact").content == v2
    assert {j["id"]: j["status"] for j in http.get("/v1/jobs").json()} == {
        job["id"]: "succeeded",
        failed["id"]: "failed",
        job2["id"]: "succeeded",
    }
    assert fetch_model_bytes(bus, "sshape", "production", timeout_s=10) == v2
    assert fetch_served(bus, "sshape", "production").version == 2  # the version behind it
    # Numbers are never reused: the next version is 3, not 1 again.
    job3 = wait_for_job(http, http.post("/v1/jobs", json={**body, "plot": False}).json()["id"])
    assert job3["version"] == 3, job3
