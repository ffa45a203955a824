"""The options model: validation with one clear line, one way in from plain data."""

import json

import pydantic
import pytest

from shared.ds import FitOptions, OptionsError, RegionOptions
from shared.ds.options import parse_assignments


def test_defaults_round_trip_through_json():
    options = FitOptions()
    assert options.k_max == 15 and options.region == RegionOptions()
    text = options.model_dump_json()
    assert FitOptions.model_validate_json(text) == options
    assert FitOptions.from_dict(json.loads(text)) == options
    schema = FitOptions.model_json_schema()  # what the trainer's REST body documents
    assert schema["additionalProperties"] is False
    assert set(schema["properties"]["k_selection"]["enum"]) == {"demos", "segments"}


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"k_selection": "segment"}, "k_selection"),
        ({"background": "sometimes"}, "background"),
        ({"k_max": 1}, "k_max"),
        ({"k_min": 6, "k_max": 4}, r"k_min \(6\) is above k_max \(4\)"),
        ({"restarts": 0}, "restarts"),
        ({"k_max": "many"}, "k_max"),
        ({"kmax": 5}, "FitOptions has no option 'kmax'"),
        ({"region": {"mesh_per_dim": 1}}, "region.mesh_per_dim"),
        ({"region": {"meshes": 3}}, "no option 'region.meshes'"),
    ],
)
def test_bad_options_are_refused_naming_the_option(data, message):
    with pytest.raises(OptionsError, match=message) as caught:
        FitOptions.from_dict(data)
    assert "\n" not in str(caught.value)
    assert isinstance(caught.value, ValueError)


def test_overrides_nest_dotted_names_and_parse_command_line_text():
    changes = parse_assignments(
        ["background_prior=none", "region.mesh_per_dim=12", "select_k=false", "tol= 1e-4"]
    )
    options = FitOptions(k_max=8).with_overrides({**changes, "region.interior": True})
    assert options.background_prior is None and options.select_k is False
    assert options.tol == 1e-4 and options.k_max == 8
    assert options.region == RegionOptions(mesh_per_dim=12, interior=True)
    with pytest.raises(OptionsError, match="not KEY=VALUE"):
        parse_assignments(["k_max"])
    with pytest.raises(OptionsError, match="k_max"):
        options.with_overrides({"k_max": "1.5"})


def test_options_are_immutable_and_validated_on_construction_too():
    options = FitOptions()
    with pytest.raises(pydantic.ValidationError):
        options.k_max = 1
    # The constructor and FastAPI (a request body) run the same checks, pydantic's error.
    with pytest.raises(pydantic.ValidationError, match="k_selection"):
        FitOptions(k_selection="typo")
    with pytest.raises(pydantic.ValidationError, match="mesh_per_dim"):
        FitOptions.model_validate({"region": {"mesh_per_dim": 0}})
