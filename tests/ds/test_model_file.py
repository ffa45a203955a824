import json

import numpy as np
import pytest

from shared.ds import ModelFileError, load_model


@pytest.fixture
def model(curve_model):
    return curve_model


def test_save_load_round_trip_is_exact(model, tmp_path):
    path = tmp_path / "model.json"
    model.save(path)
    loaded = load_model(path)
    X = np.random.default_rng(0).normal(size=(50, 2)) * 3
    assert np.array_equal(loaded.velocity(X), model.velocity(X))
    assert np.array_equal(loaded.jacobian(X), model.jacobian(X))
    assert np.array_equal(loaded.likelihood(X), model.likelihood(X))
    assert loaded.report.to_dict() == model.report.to_dict()
    assert loaded.options == model.options
    loaded.save(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_text() == path.read_text()


def test_file_is_self_describing_json(model, tmp_path):
    path = tmp_path / "model.json"
    model.save(path)
    data = json.loads(path.read_text())
    for key in (
        "format_version",
        "dim",
        "priors",
        "means",
        "covariances",
        "attractors",
        "report",
        "data_hash",
        "options",
    ):
        assert key in data
    assert len(data["priors"]) == len(data["means"]) == len(data["covariances"])
    assert data["n_components"] == model.n_components


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("not json", "not JSON"),
        ('{"format": "something else"}', "not an Attractor model"),
        ('{"format": "attractor.stable-ds", "format_version": 99}', "format version 99"),
        ('{"format": "attractor.stable-ds", "format_version": 1}', "dim: must be"),
    ],
)
def test_bad_model_files_are_named(tmp_path, text, message):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(ModelFileError, match=message):
        load_model(path)
    with pytest.raises(ModelFileError, match="no such file"):
        load_model(tmp_path / "missing.json")


def test_bad_training_options_in_a_model_file_are_named(model, tmp_path):
    data = model.to_dict()
    data["options"]["k_selection"] = "everything"
    path = tmp_path / "model.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ModelFileError, match="training options: k_selection"):
        load_model(path)
