"""The matrix of bad inputs: each gets a 4xx whose message names the field, never a 500,
and nothing stored changes (checked after the whole matrix)."""

from __future__ import annotations

import hashlib
import json
import sqlite3
from pathlib import Path

import pytest

from tests.services.trainer.service import Trainer, train_sshape
from tests.support.small_demos import demos_csv, sshape

MAX_SAMPLES = 2000
MISSING_ID = "0123456789abcdef"


def _demo(n: int = 12, d: int = 2, **change) -> dict:
    demo = {"t": [0.1 * i for i in range(n)], "x": [[1.0 - i / n] * d for i in range(n)]}
    return {**demo, **change}


def _dataset(*demos: dict, **change) -> dict:
    return {"name": "bad", "demos": list(demos), **change}


def _nan_text(literal: str) -> str:
    body = json.dumps(_dataset(_demo()))
    return body.replace('"t": [0.0', f'"t": [{literal}', 1)


JSON = {"Content-Type": "application/json"}
CSV = {"Content-Type": "text/csv"}
GOOD_CSV = demos_csv(sshape(1))


def _csv(**change) -> tuple:
    return ("POST", "/v1/datasets?name=bad", {"headers": CSV, **change})


def _post_dataset(body=None, **kwargs) -> tuple:
    if body is not None:
        kwargs["content"] = body if isinstance(body, (str, bytes)) else json.dumps(body)
        kwargs.setdefault("headers", JSON)
    return ("POST", "/v1/datasets", kwargs)


def _job(**change) -> tuple:
    return ("POST", "/v1/jobs", {"json_job": change})


# (id, request, status, words the message must contain)
CASES = [
    ("nan-literal", _post_dataset(_nan_text("NaN")), 422, ["demos.0.t.0", "finite"]),
    ("infinity-literal", _post_dataset(_nan_text("Infinity")), 422, ["demos.0.t.0"]),
    ("minus-infinity", _post_dataset(_nan_text("-Infinity")), 422, ["demos.0.t.0"]),
    ("overflow-to-inf", _post_dataset(_nan_text("1e999")), 422, ["demos.0.t.0"]),
    (
        "ragged-x",
        _post_dataset(_dataset(_demo(x=[[0.0, 1.0]] * 11 + [[0.0]]))),
        422,
        ["demos.0", "ragged"],
    ),
    (
        "different-dimension",
        _post_dataset(_dataset(_demo(), _demo(d=3))),
        422,
        ["body.demos", "demonstration 1 has dimension 3"],
    ),
    ("too-few-samples", _post_dataset(_dataset(_demo(n=9))), 422, ["body.demos", "at least 10"]),
    (
        "timestamps-wrong-length",
        _post_dataset(_dataset(_demo(t=[0.1 * i for i in range(11)]))),
        422,
        ["body.demos", "time stamps"],
    ),
    (
        "timestamps-not-increasing",
        _post_dataset(_dataset(_demo(t=[0.0] * 12))),
        422,
        ["body.demos", "non-increasing"],
    ),
    ("no-demos", _post_dataset(_dataset()), 422, ["body.demos"]),
    (
        "too-many-samples",
        _post_dataset(_dataset(*[_demo(n=1001)] * 2)),
        422,
        ["body.demos", f"at most {MAX_SAMPLES}"],
    ),
    (
        "too-many-bytes",
        _post_dataset(_dataset(_demo(n=60000))),
        413,
        ["body", "--max-upload-mb"],
    ),
    (
        "too-many-bytes-chunked",
        (
            "POST",
            "/v1/datasets",
            {"chunked": json.dumps(_dataset(_demo(n=60000))), "headers": JSON},
        ),
        413,
        ["body", "--max-upload-mb"],
    ),
    (
        "job-too-many-bytes-chunked",
        ("POST", "/v1/jobs", {"chunked": '{"model_name": "' + "a" * 2**21 + '"}', "headers": JSON}),
        413,
        ["body", "--max-upload-mb"],
    ),
    ("deeply-nested", _post_dataset("[" * 5000 + "]" * 5000), 422, ["body", "recursion"]),
    ("not-json", _post_dataset(b"\xff\xfe\x00garbage"), 422, ["body", "Invalid JSON"]),
    ("empty-body", _post_dataset(""), 422, ["body", "Invalid JSON"]),
    ("unknown-field", _post_dataset(_dataset(_demo(), owner="me")), 422, ["body.owner"]),
    ("unknown-demo-field", _post_dataset(_dataset(_demo(w=[1.0]))), 422, ["body.demos.0.w"]),
    ("traversal-name", _post_dataset(_dataset(_demo(), name="../etc")), 422, ["body.name"]),
    ("encoded-name", _post_dataset(_dataset(_demo(), name="%2e%2e%2fetc")), 422, ["body.name"]),
    ("uppercase-name", _post_dataset(_dataset(_demo(), name="Reach")), 422, ["body.name"]),
    ("name-too-long", _post_dataset(_dataset(_demo(), name="a" * 65)), 422, ["body.name"]),
    (
        "velocity-shape",
        _post_dataset(_dataset(_demo(v=[[0.0, 0.0]] * 11))),
        422,
        ["body.demos", "velocities"],
    ),
    ("string-numbers", _post_dataset(_dataset(_demo(t="soon"))), 422, ["body.demos.0.t"]),
    (
        "wrong-content-type",
        _post_dataset("x", headers={"Content-Type": "text/plain"}),
        415,
        ["content-type"],
    ),
    (
        "csv-without-name",
        ("POST", "/v1/datasets", {"headers": CSV, "content": GOOD_CSV}),
        422,
        ["query.name"],
    ),
    (
        "csv-traversal-name",
        ("POST", "/v1/datasets?name=..%2Fetc", {"headers": CSV, "content": GOOD_CSV}),
        422,
        ["query.name"],
    ),
    ("csv-not-utf8", _csv(content=b"demo,t,x1\n\xff\xfe"), 422, ["body", "UTF-8"]),
    ("csv-no-t-column", _csv(content="demo,x1\n0,1.0\n"), 422, ["body", "'t' column"]),
    ("csv-nan", _csv(content=GOOD_CSV.replace("\n0,", "\n0,nan,", 1)), 422, ["body", "line 2"]),
    (
        "csv-nan-value",
        _csv(
            content="demo,t,x1\n" + "".join(f"0,{i},{'nan' if i == 3 else 1}\n" for i in range(12))
        ),
        422,
        ["body", "NaN"],
    ),
    ("csv-empty", _csv(content=""), 422, ["body", "empty"]),
    # jobs
    ("job-unknown-dataset", _job(dataset_id=MISSING_ID), 404, [f"no dataset '{MISSING_ID}'"]),
    ("job-bad-dataset-id", _job(dataset_id="../../x"), 422, ["body.dataset_id"]),
    ("job-slash-name", _job(model_name="a/b"), 422, ["body.model_name"]),
    ("job-dotdot-name", _job(model_name=".."), 422, ["body.model_name"]),
    ("job-unknown-field", _job(priority=1), 422, ["body.priority"]),
    ("job-unknown-option", _job(options={"k_maxx": 3}), 422, ["body.options.k_maxx"]),
    ("job-k-range", _job(options={"k_min": 5, "k_max": 3}), 422, ["body.options", "k_min"]),
    ("job-k-max-too-big", _job(options={"k_max": 1000}), 422, ["options.k_max", "at most 40"]),
    ("job-k-max-too-small", _job(options={"k_max": 1}), 422, ["body.options.k_max"]),
    ("job-negative-restarts", _job(options={"restarts": 0}), 422, ["body.options.restarts"]),
    ("job-bad-enum", _job(options={"background": "maybe"}), 422, ["body.options.background"]),
    (
        "job-nan-option",
        ("POST", "/v1/jobs", {"job_text": '"confidence_threshold": NaN'}),
        422,
        ["options.confidence_threshold", "finite"],
    ),
    (
        "job-infinite-option",
        ("POST", "/v1/jobs", {"job_text": '"confidence_threshold": Infinity'}),
        422,
        ["options.confidence_threshold"],
    ),
    (
        "job-mesh-too-small",
        _job(options={"region": {"mesh_per_dim": 1}}),
        422,
        ["body.options.region.mesh_per_dim"],
    ),
    (
        "job-mesh-too-big",
        _job(options={"region": {"mesh_per_dim": 1000}}),
        422,
        ["options.region.mesh_per_dim", "at most 100"],
    ),
    (
        "job-region-unknown",
        _job(options={"region": {"radius": 1}}),
        422,
        ["body.options.region.radius"],
    ),
    ("job-target-dimension", _job(targets=[[0.0, 0.0, 0.0]]), 422, ["body.targets", "2 values"]),
    (
        "job-target-nan",
        ("POST", "/v1/jobs", {"job_text": '"targets": [[NaN, 0]]'}),
        422,
        ["body.targets.0.0"],
    ),
    ("job-no-targets", _job(targets=[]), 422, ["body.targets"]),
    ("job-reserved-alias", _job(alias="latest"), 422, ["alias", "reserved"]),
    ("job-number-alias", _job(alias="7"), 422, ["alias", "reserved"]),
    ("job-not-json", ("POST", "/v1/jobs", {"content": b"{oops", "headers": JSON}), 422, ["body"]),
    (
        "job-deeply-nested",
        ("POST", "/v1/jobs", {"content": "[" * 5000 + "]" * 5000, "headers": JSON}),
        400,
        ["body"],
    ),
    ("job-missing", ("GET", f"/v1/jobs/{MISSING_ID}", {}), 404, [f"no job '{MISSING_ID}'"]),
    ("job-bad-id", ("GET", "/v1/jobs/..%2F..%2Fetc", {}), 404, ["Not Found"]),
    ("job-bad-id-pattern", ("GET", "/v1/jobs/xyz", {}), 422, ["path.job_id"]),
    ("job-bad-status", ("GET", "/v1/jobs?status=bogus", {}), 422, ["query.status"]),
    ("cancel-missing", ("DELETE", f"/v1/jobs/{MISSING_ID}", {}), 404, ["no job"]),
    ("cancel-finished", ("DELETE", "/v1/jobs/{job}", {}), 409, ["already succeeded"]),
    # models
    ("model-uppercase", ("GET", "/v1/models/UPPER/versions", {}), 422, ["path.name"]),
    ("model-missing", ("GET", "/v1/models/nobody/versions", {}), 404, ["no model 'nobody'"]),
    ("model-encoded-dots", ("GET", "/v1/models/%2e%2e/versions", {}), 422, ["path.name"]),
    (
        "model-traversal",
        ("GET", "/v1/models/..%2F..%2Fetc/versions/1/artifact", {}),
        404,
        ["Not Found"],
    ),
    ("version-zero", ("GET", "/v1/models/sshape/versions/0", {}), 422, ["path.version"]),
    ("version-text", ("GET", "/v1/models/sshape/versions/abc", {}), 422, ["path.version"]),
    ("version-huge", ("GET", "/v1/models/sshape/versions/99999999999", {}), 422, ["path.version"]),
    ("version-missing", ("GET", "/v1/models/sshape/versions/99", {}), 404, ["no version 99"]),
    (
        "artifact-missing",
        ("GET", "/v1/models/sshape/versions/99/artifact", {}),
        404,
        ["no version 99"],
    ),
    ("plot-missing", ("GET", "/v1/models/sshape/versions/99/plot.png", {}), 404, ["no version 99"]),
    (
        "alias-missing",
        ("GET", "/v1/models/sshape/aliases/staging", {}),
        404,
        ["no alias 'staging'"],
    ),
    (
        "alias-to-missing",
        ("PUT", "/v1/models/sshape/aliases/staging", {"json": {"version": 99}}),
        404,
        ["no version 99"],
    ),
    (
        "alias-negative",
        ("PUT", "/v1/models/sshape/aliases/staging", {"json": {"version": -1}}),
        422,
        ["body.version"],
    ),
    (
        "alias-text-version",
        ("PUT", "/v1/models/sshape/aliases/staging", {"json": {"version": "one"}}),
        422,
        ["body.version"],
    ),
    (
        "alias-extra",
        ("PUT", "/v1/models/sshape/aliases/staging", {"json": {"version": 1, "x": 1}}),
        422,
        ["body.x"],
    ),
    ("alias-no-body", ("PUT", "/v1/models/sshape/aliases/staging", {}), 422, ["body"]),
    (
        "alias-reserved",
        ("PUT", "/v1/models/sshape/aliases/latest", {"json": {"version": 1}}),
        422,
        ["path.alias", "reserved"],
    ),
    (
        "alias-events",
        ("PUT", "/v1/models/sshape/aliases/events", {"json": {"version": 1}}),
        422,
        ["path.alias"],
    ),
    (
        "alias-uppercase",
        ("PUT", "/v1/models/sshape/aliases/Prod", {"json": {"version": 1}}),
        422,
        ["path.alias"],
    ),
    ("delete-missing", ("DELETE", "/v1/models/sshape/versions/99", {}), 404, ["no version 99"]),
    (
        "delete-aliased",
        ("DELETE", "/v1/models/sshape/versions/1", {}),
        409,
        ["aliased as production"],
    ),
]


@pytest.fixture(scope="module")
def trainer(module_procs, module_env, tmp_path_factory):
    data = tmp_path_factory.mktemp("trainer") / "data"
    flags = ["--max-upload-mb", "1", "--max-samples", str(MAX_SAMPLES)]
    trainer = Trainer(module_procs, module_env, data, *flags).start()
    http = trainer.client()
    dataset, job = train_sshape(http, alias="production")
    assert job["status"] == "succeeded", job
    trainer.dataset_id = dataset["id"]
    trainer.job_id = job["id"]
    trainer.snapshot = _state(trainer)
    return trainer


def _state(trainer: Trainer) -> dict:
    """What is stored: every listing, every file's hash, and the registry's rows."""
    http = trainer.client()
    listings = {
        path: http.get(path).json()
        for path in ("/v1/datasets", "/v1/jobs", "/v1/models", "/v1/models/sshape/versions")
    }
    files = {
        str(p.relative_to(trainer.data_dir)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(Path(trainer.data_dir).rglob("*"))
        if p.is_file() and not p.name.startswith("registry.sqlite3")
    }
    with sqlite3.connect(f"file:{trainer.data_dir / 'registry.sqlite3'}?mode=ro", uri=True) as db:
        rows = {
            table: db.execute(f"SELECT * FROM {table} ORDER BY 1, 2").fetchall()
            for table in ("datasets", "jobs", "models", "versions", "aliases")
        }
    return {"listings": listings, "files": files, "rows": rows}


def _send(trainer: Trainer, method: str, path: str, kwargs: dict):
    kwargs = dict(kwargs)
    job = {"dataset_id": trainer.dataset_id, "model_name": "sshape"}
    if "json_job" in kwargs:
        kwargs["json"] = {**job, **kwargs.pop("json_job")}
    if "job_text" in kwargs:
        # Literal NaN and Infinity are not JSON, but Python's parser takes them: send as text.
        if kwargs["job_text"].startswith('"targets"'):
            text = json.dumps(job)[:-1] + ", " + kwargs.pop("job_text") + "}"
        else:
            text = json.dumps(job)[:-1] + ', "options": {' + kwargs.pop("job_text") + "}}"
        kwargs.update(content=text, headers=JSON)
    if "chunked" in kwargs:  # no Content-Length: the limit must hold while reading
        data = kwargs.pop("chunked").encode()
        kwargs["content"] = (data[i : i + 2**16] for i in range(0, len(data), 2**16))
    return trainer.client().request(method, path.format(job=trainer.job_id), **kwargs)


@pytest.mark.parametrize(
    ("request_", "status", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_input_is_refused_naming_the_field(trainer, request_, status, words):
    method, path, kwargs = request_
    answer = _send(trainer, method, path, kwargs)
    assert answer.status_code == status, answer.text
    detail = answer.json()["detail"]
    assert isinstance(detail, str) and "\n" not in detail
    for word in words:
        assert word in detail, (word, detail)


def test_nothing_stored_changed(trainer):
    assert _state(trainer) == trainer.snapshot
    assert trainer.client().get("/readyz").status_code == 200
