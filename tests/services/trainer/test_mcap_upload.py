"""A teaching recording uploaded as a dataset: the demonstrations `demos-from-log` extracts."""

from __future__ import annotations

import pytest

from shared.teach.extract import demos_from_log
from tests.services.trainer.service import Trainer
from tests.support.recordings import write_recording

MCAP = {"Content-Type": "application/x-mcap"}


@pytest.fixture(scope="module")
def trainer(module_procs, module_env, tmp_path_factory) -> Trainer:
    return Trainer(module_procs, module_env, tmp_path_factory.mktemp("data")).start()


def test_a_recording_becomes_the_demonstrations_extracted_from_it(trainer, tmp_path) -> None:
    recording = tmp_path / "taught.mcap"
    write_recording(recording)
    expected = demos_from_log(recording, "katana", "box")
    http = trainer.client()
    url = "/v1/datasets?name=taught&robot=katana&target_frame=box"
    first = http.post(url, content=recording.read_bytes(), headers=MCAP)
    assert first.status_code == 201, first.text
    info = first.json()
    assert (info["n_demos"], info["dim"]) == (len(expected), 3)
    assert info["n_samples"] == sum(len(d.t) for d in expected)
    again = http.post(url, content=recording.read_bytes(), headers=MCAP)
    assert again.status_code == 200 and again.json()["id"] == info["id"]


@pytest.mark.parametrize(
    ("query", "body", "words"),
    [
        ("name=t&robot=hoap3&target_frame=box", "recording", "no robots/hoap3/ee_pose"),
        ("name=t&robot=katana&target_frame=ball", "recording", "no targets/ball/pose"),
        ("name=t&target_frame=box", "recording", "robot"),
        ("robot=katana", "recording", "name"),
        ("name=t&robot=katana", b"not an mcap file at all", "not an MCAP recording"),
        ("name=t&robot=../etc&target_frame=box", "recording", "robot"),
    ],
)
def test_a_bad_recording_upload_names_the_problem(trainer, tmp_path, query, body, words) -> None:
    if body == "recording":
        write_recording(tmp_path / "r.mcap")
        body = (tmp_path / "r.mcap").read_bytes()
    http = trainer.client()
    before = http.get("/v1/datasets").json()
    answer = http.post(f"/v1/datasets?{query}", content=body, headers=MCAP)
    assert 400 <= answer.status_code < 500, answer.text
    assert words in answer.text
    assert http.get("/v1/datasets").json() == before
