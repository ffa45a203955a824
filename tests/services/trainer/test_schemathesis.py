"""A bounded schemathesis run against the OpenAPI document: no 5xx, answers as documented.

The run is seeded and bounded (-n examples per operation); known identifiers (a real
dataset, job, model, version and alias) are offered half the time so that the requests
reach past the 404s. Excluded checks: `positive_data_acceptance` (the schema cannot say
that demonstrations need increasing time stamps, or that a job may cost only so much)
and `allow_header_conformance` (405 answers to OPTIONS carry no Allow header).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

from tests.services.trainer.service import Trainer, train_sshape

EXAMPLES_PER_OPERATION = 12


def _config(path: Path, known: dict[str, list]) -> Path:
    lines = []
    for name, values in known.items():
        lines += [f"[dictionaries.{name}]", f"values = {json.dumps(values)}", ""]
    lines.append("[parameters]")
    for name in known:
        lines.append(f'"path.{name}" = {{ dictionary = "{name}", probability = 0.5 }}')
    path.write_text("\n".join(lines) + "\n")
    return path


def test_schemathesis_finds_no_server_error(procs, env, tmp_path):
    flags = ["--workers", "1", "--max-queued", "2", "--max-upload-mb", "1"]
    trainer = Trainer(procs, env, tmp_path / "data", *flags).start()
    http = trainer.client()
    dataset, job = train_sshape(http, alias="production")
    assert job["status"] == "succeeded", job
    known = {
        "dataset_id": [dataset["id"]],
        "job_id": [job["id"]],
        "name": ["sshape"],
        "version": [1],
        "alias": ["production"],
    }
    config = _config(tmp_path / "schemathesis.toml", known)
    before = len(trainer.log())  # (the 503s of /readyz while the workers started)
    report = tmp_path / "report.json"
    exclude = "positive_data_acceptance,allow_header_conformance"
    run = subprocess.run(
        [
            str(Path(sys.executable).with_name("schemathesis")),
            "--config-file",
            str(config),
            "--no-color",
            "run",
            f"{trainer.url}/openapi.json",
            "--checks",
            "all",
            "--exclude-checks",
            exclude,
            "--max-examples",
            str(EXAMPLES_PER_OPERATION),
            "--seed",
            "1",
            "--generation-database",
            "none",
            "--workers",
            "1",
            "--request-timeout",
            "10",
            "--report",
            "json",
            "--report-json-path",
            str(report),
        ],
        capture_output=True,
        text=True,
        timeout=150,
        cwd=tmp_path,
    )
    result = json.loads(report.read_text())
    generated = result["test_cases"]["generated"]
    print(f"schemathesis: {generated} test cases, failures {result['failures']}")
    assert run.returncode == 0, run.stdout[-6000:]
    assert generated >= 200 and result["failures"] == [] and result["errors"] == []
    statuses = re.findall(r'HTTP/1\.1" (\d{3})', trainer.log()[before:])
    assert len(statuses) >= generated and not [s for s in statuses if s.startswith("5")]
    assert http.get("/readyz").status_code == 200
