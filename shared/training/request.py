"""The body of `POST /v1/jobs`: which dataset, which model name, and the fit's options.

`options` is the learning core's own FitOptions model; on top of its checks the trainer
caps what one job may cost (a shared service must not take a fit that never ends) and
refuses NaN and infinite numbers anywhere.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

from shared.ds.options import FitOptions
from shared.registry.names import NAME_PATTERN, check_alias

# The most one job may ask for: option -> largest value.
LIMITS: dict[str, float] = {
    "k_max": 40,
    "restarts": 20,
    "n_init": 20,
    "max_iter": 10_000,
    "synthetic_copies": 50,
    "region.mesh_per_dim": 100,
    "region.max_starts": 10_000,
    "region.max_steps": 100_000,
    "region.max_shrinks": 50,
}


class JobRequest(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    dataset_id: str = Field(pattern=r"^[0-9a-f]{16}$", description="from POST /v1/datasets")
    model_name: str = Field(pattern=NAME_PATTERN, description="the model the version is of")
    options: FitOptions = Field(default_factory=FitOptions)
    targets: list[Annotated[list[float], Field(min_length=1)]] | None = Field(
        default=None,
        min_length=1,
        max_length=64,
        description="the attractor(s); default: the demonstrations' mean end point",
    )
    plot: bool = Field(default=True, description="draw the figure served at .../plot.png")
    alias: str | None = Field(
        default=None,
        pattern=NAME_PATTERN,
        description="point this alias (e.g. production) at the new version",
    )

    @model_validator(mode="after")
    def _within_limits(self) -> JobRequest:
        values = _flatten(self.options.model_dump())
        for name, value in values.items():
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"options.{name} must be a finite number, not {value}")
            limit = LIMITS.get(name)
            if limit is not None and value is not None and value > limit:
                raise ValueError(
                    f"options.{name} is {value}; this trainer allows at most {limit:g}"
                )
        if self.alias is not None:
            check_alias(self.alias)
        return self

    def fit_options(self) -> dict[str, Any]:
        return self.options.model_dump(mode="json")


def _flatten(data: dict, prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(_flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out
