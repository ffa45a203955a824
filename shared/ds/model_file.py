"""Checks of a model file's contents before a model is built from them.

A file edited by hand, written by other code or damaged must not give a model whose
velocities are NaN (a NaN covariance), that weighs components negatively, or that points
at components it does not have. `check_model_data` raises ModelFileError naming the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

PRIOR_SUM_TOLERANCE = 1e-6
SYMMETRY_TOLERANCE = 1e-8  # relative to the covariance's largest entry


class ModelFileError(ValueError):
    """A model file that cannot be read; the message names the problem."""


def check_model_data(data: Any, format_name: str, format_version: int) -> None:
    """Every field a model is built from: types, shapes, finiteness and meaning."""
    if not isinstance(data, Mapping):
        raise ModelFileError(f"holds a JSON {_json_type(data)}, not an object (a model)")
    if data.get("format") != format_name:
        raise ModelFileError(f"not an Attractor model (format {data.get('format')!r})")
    version = data.get("format_version")
    if type(version) is not int:
        raise ModelFileError(
            f"format_version must be the integer {format_version}, got the"
            f" {_json_type(version)} {version!r}"
        )
    if version != format_version:
        raise ModelFileError(f"model format version {version}; this reads {format_version}")
    dim = _whole(data, "dim", low=1)
    priors = _array(data, "priors", ndim=1)
    k = len(priors)
    if k == 0:
        raise ModelFileError("priors: no components")
    if np.any(priors < 0):
        raise ModelFileError(
            f"priors: component {int(np.argmax(priors < 0))} has a negative weight"
        )
    if abs(priors.sum() - 1) > PRIOR_SUM_TOLERANCE:
        raise ModelFileError(f"priors: they sum to {priors.sum():.9g}, not 1")
    _array(data, "means", shape=(k, 2 * dim))
    covariances = _array(data, "covariances", shape=(k, 2 * dim, 2 * dim))
    for index, cov in enumerate(covariances):
        _check_spd(cov, index)
    attractors = _array(data, "attractors")
    if attractors.ndim == 1 and attractors.size == dim:
        attractors = attractors[None]
    if attractors.ndim != 2 or attractors.shape[1] != dim or len(attractors) == 0:
        raise ModelFileError(
            f"attractors: need one or more points of dimension {dim}, got shape {attractors.shape}"
        )
    fixed = _indices(data, "attractor_components", k)
    if len(fixed) != len(attractors):
        raise ModelFileError(
            f"attractor_components: {len(fixed)} for {len(attractors)} attractor(s)"
        )
    background = _indices(data, "background_components", k)
    if set(fixed) & set(background):
        raise ModelFileError("a component is both an attractor's and a background one")
    if len(background) >= k:
        raise ModelFileError("background_components: every component is a background one")
    if "n_components" in data and data["n_components"] != k - len(background):
        raise ModelFileError(
            f"n_components is {data['n_components']!r}; priors and background_components"
            f" give {k - len(background)}"
        )
    for name, kind in (("options", Mapping), ("report", Mapping), ("data_hash", str)):
        if not isinstance(data.get(name), kind):
            missing = name not in data
            raise ModelFileError(
                f"{name}: missing" if missing else f"{name}: wrong type ({_json_type(data[name])})"
            )
    for name, kind in (("passed", bool), ("k", int), ("attempts", list), ("regions", list)):
        if not isinstance(data["report"].get(name), kind):
            raise ModelFileError(f"report.{name}: missing or of the wrong type")


def _check_spd(cov: np.ndarray, index: int) -> None:
    scale = np.abs(cov).max()
    if not np.allclose(cov, cov.T, rtol=0, atol=SYMMETRY_TOLERANCE * max(scale, 1e-300)):
        raise ModelFileError(f"covariances[{index}]: not symmetric")
    try:
        np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        raise ModelFileError(f"covariances[{index}]: not positive definite") from None


def _array(data: Mapping, name: str, ndim: int | None = None, shape=None) -> np.ndarray:
    if name not in data:
        raise ModelFileError(f"{name}: missing")
    value = data[name]
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelFileError(f"{name}: not an array of numbers") from None
    if any(isinstance(v, bool | str) for v in np.array(value, dtype=object).ravel()):
        raise ModelFileError(f"{name}: not an array of numbers")
    if ndim is not None and array.ndim != ndim:
        raise ModelFileError(f"{name}: expected {ndim} dimension(s), got shape {array.shape}")
    if shape is not None and array.shape != shape:
        raise ModelFileError(f"{name}: expected shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ModelFileError(f"{name}: has NaN or infinite values")
    return array


def _whole(data: Mapping, name: str, low: int) -> int:
    value = data.get(name)
    if type(value) is not int or value < low:
        raise ModelFileError(f"{name}: must be an integer >= {low}, got {value!r}")
    return value


def _indices(data: Mapping, name: str, k: int) -> list[int]:
    values = data.get(name)
    if not isinstance(values, list) or any(type(v) is not int for v in values):
        raise ModelFileError(f"{name}: must be a list of component indices, got {values!r}")
    for v in values:
        if not 0 <= v < k:
            raise ModelFileError(f"{name}: component {v} is out of range (the model has {k})")
    if len(set(values)) != len(values):
        raise ModelFileError(f"{name}: a component is listed twice")
    return values


def _json_type(value: Any) -> str:
    names = {dict: "object", list: "array", str: "string", bool: "boolean", type(None): "null"}
    for kind, name in names.items():
        if isinstance(value, kind):
            return name
    return "number" if isinstance(value, int | float) else type(value).__name__
