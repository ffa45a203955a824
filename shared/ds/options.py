"""The options of a fit as validated models: what the CLI, the benches, the model file and
the trainer's REST body all build a fit from.

`FitOptions.from_dict(data)` and `options.with_overrides(changes)` are the one way in from
outside data (a model file's "options", KEY=VALUE flags); a bad value raises
`OptionsError` with one line naming the option. (The constructor and FastAPI's body
validation raise pydantic's ValidationError, also a ValueError, with the same checks.)
The models are immutable: a changed copy comes from `with_overrides`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator


class OptionsError(ValueError):
    """Options that cannot be used; the message names the option and the problem."""


class _Options(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Self:
        """Validated options from plain data (nested dicts for nested options)."""
        if not isinstance(data, Mapping):
            raise OptionsError(f"{cls.__name__} must be a mapping, not {type(data).__name__}")
        try:
            return cls.model_validate(dict(data))
        except ValidationError as error:
            raise OptionsError(describe(error, cls.__name__)) from None

    def with_overrides(self, changes: Mapping[str, Any]) -> Self:
        """A validated copy with `changes`, named as in from_dict or dotted (region.max_steps)."""
        return self.from_dict(_merge(self.model_dump(), _nest(changes)))


class RegionOptions(_Options):
    """How the region of applicability C is estimated and verified (region.py)."""

    expansion: float = Field(
        0.5, ge=0, description="C starts as the data box widened by this fraction on each side"
    )
    mesh_per_dim: int = Field(10, ge=2, description="mesh nodes per dimension")
    max_starts: int = Field(
        800, ge=1, description="above this, boundary starts are drawn at random instead"
    )
    interior: bool = Field(False, description="also start from the interior of C")
    shrink_fraction: float = Field(
        0.5, gt=0, le=1, description="a failing face moves by this share of its margin"
    )
    max_shrinks: int = Field(8, ge=0)
    convergence_tolerance: float = Field(0.02, gt=0, description="of the data's largest extent")
    stall_speed: float = Field(1e-3, ge=0, description="of the demonstrations' median speed")
    leave_margin: float = Field(
        0.5, ge=0, description="of C's extent: a start this far outside C has diverged"
    )
    max_steps: int = Field(1000, ge=1)
    step_length: float = Field(0.04, gt=0, description="largest step, as a share of C's diagonal")


class FitOptions(_Options):
    """The Table III loop's options (learn.py); every default is the one the benches use."""

    k_min: int = Field(2, ge=1, description="K the loop starts from")
    k_max: int = Field(15, ge=2, description="largest K the loop tries")
    restarts: int = Field(
        3,
        ge=1,
        description="fits at each K before K + 1, each with a new seed and more synthetic data",
    )
    n_init: int = Field(
        1, ge=1, description="k-means/EM initialisations inside one restart (best kept)"
    )
    reg_covar: float = Field(1e-5, ge=0, description="relative to each feature's variance")
    tol: float = Field(1e-3, gt=0)
    max_iter: int = Field(300, ge=1)
    synthetic_radius: float = Field(
        0.1, ge=0, description="of the data's largest extent; grows by this at each restart"
    )
    synthetic_copies: int = Field(6, ge=0)
    path_spacing: float = Field(
        0.0,
        ge=0,
        le=1,
        description="EM's samples spaced by time (0) or evenly along each path (1), or between",
    )
    rest_speed: float | None = Field(
        None,
        ge=0,
        le=1,
        description="drop each demonstration's leading samples slower than this share of its"
        " median speed: the motion had not started (None: keep them; LASA is slightly better"
        " with 0.1, the taught robot tasks worse)",
    )
    rest_share: float = Field(
        0.0,
        ge=0,
        lt=1,
        description="with rest_speed: only where those samples are more than this share of"
        " the demonstration",
    )
    spurious_check: bool = Field(
        True,
        description="fail a fit with a stable equilibrium among the data found by Newton's"
        " method (equilibria.py), which the region check's rollouts can step over",
    )
    tracking_tolerance: float | None = Field(
        0.05, gt=0, description="mean path deviation, share of the extent (None: no check)"
    )
    detour_tolerance: float | None = Field(
        0.075,
        gt=0,
        description="mean distance of the reproductions to the demonstrations, per unit of"
        " their length, share of the extent: a detour past a corner (None: no check)",
    )
    speed_limit: float | None = Field(
        8.0,
        gt=0,
        description="reject a fit faster than this times the fastest demonstration near the"
        " data (None: no check)",
    )
    select_k: bool = Field(
        True, description="go on past the first accepted K to the one held-out data supports"
    )
    k_selection: Literal["demos", "segments"] = Field(
        "demos", description='what is held out: whole "demos", or "segments" of each'
    )
    background: Literal["when-needed", "always", "never"] = Field(
        "when-needed",
        description='the far-field component: "when-needed" adds it only to a fit whose'
        ' region check failed without it; "always"; "never" (as does background_prior=None)',
    )
    background_prior: float | None = Field(
        1e-4, gt=0, lt=1, description="weight of the far-field component"
    )
    background_scale: float = Field(
        10.0, gt=0, description="its standard deviation, in data extents"
    )
    check_region: bool = True
    region: RegionOptions = Field(default_factory=RegionOptions)
    multi_attractor: bool = Field(False, description="group demonstrations by their end points")
    end_spread: float = Field(
        0.1, gt=0, description="ends farther apart than this share of the extent: not one target"
    )
    confidence_threshold: float = Field(-10.0, description="of the confidence map (GMRDynamics)")
    random_state: int | None = Field(0, ge=0)

    @model_validator(mode="after")
    def _k_range(self) -> FitOptions:
        if self.k_min > self.k_max:
            raise ValueError(f"k_min ({self.k_min}) is above k_max ({self.k_max})")
        return self


def parse_assignments(items: Iterable[str]) -> dict[str, Any]:
    """KEY=VALUE texts (command-line flags) as overrides for `with_overrides`.

    "none" and "null" stand for None; the models convert the rest ("12", "0.5", "true",
    "segments") to each option's type, or say why they cannot.
    """
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise OptionsError(f"{item!r} is not KEY=VALUE")
        text = text.strip()
        out[key.strip()] = None if text.lower() in ("none", "null") else text
    return out


def describe(error: ValidationError, model: str) -> str:
    """One line for every problem pydantic found."""
    problems = []
    for problem in error.errors():
        where = ".".join(str(part) for part in problem["loc"])
        if problem["type"] == "extra_forbidden":
            problems.append(f"{model} has no option {where!r}")
        elif where:
            problems.append(f"{where}: {problem['msg']} (got {problem['input']!r})")
        else:
            problems.append(problem["msg"].removeprefix("Value error, "))
    return "; ".join(problems)


def _nest(changes: Mapping[str, Any]) -> dict[str, Any]:
    """{"region.mesh_per_dim": 12} as {"region": {"mesh_per_dim": 12}}."""
    out: dict[str, Any] = {}
    for key, value in changes.items():
        head, _, rest = str(key).partition(".")
        out = _merge(out, {head: _nest({rest: value}) if rest else value})
    return out


def _merge(base: dict[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in changes.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(dict(out[key]), value)
        else:
            out[key] = value
    return out
