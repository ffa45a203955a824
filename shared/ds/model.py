"""A learned stable dynamical system: the estimator, its read-out, and its JSON file.

The model file is plain JSON (a C++ or MATLAB user can read it with any JSON library):
format version, dimension, K, priors, means and covariances over (x, x_dot), the
attractors and their fixed components, the training options, the stability report and
a hash of the training data.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shared import files
from shared.ds.demos import DemoError, Demonstration, data_hash
from shared.ds.gmr import GMRDynamics
from shared.ds.model_file import ModelFileError, check_model_data
from shared.ds.options import FitOptions, OptionsError
from shared.ds.report import TrainingReport
from shared.ds.rk4 import integrate_rk4

if TYPE_CHECKING:  # the training code (scikit-learn) loads only when a model is fitted
    from shared.ds.learn import AttemptHook, Progress

FORMAT = "attractor.stable-ds"
FORMAT_VERSION = 1


class StableDS:
    """xi_dot = f(xi) learned from demonstrations, stable at its attractor(s).

    Follows scikit-learn's conventions: options in __init__, `fit` returns self, learned
    attributes end in an underscore.
    """

    def __init__(self, options: FitOptions | None = None) -> None:
        self.options = options or FitOptions()

    def fit(
        self,
        demos: Sequence[Demonstration],
        targets: np.ndarray | None = None,
        labels: Sequence[int] | None = None,
        progress: Progress | None = None,
        on_attempt: AttemptHook | None = None,
    ) -> StableDS:
        from shared.ds.learn import train  # a controller that only reads models never needs it

        trained = train(demos, self.options, targets, labels, progress, on_attempt)
        self.weights_ = trained.weights
        self.means_ = trained.means
        self.covariances_ = trained.covariances
        self.attractors_ = trained.attractors
        self.attractor_components_ = trained.attractor_components
        self.background_components_ = trained.background_components
        self.report_ = trained.report
        self.data_hash_ = data_hash(demos)
        self._build()
        return self

    def _build(self) -> None:
        confidence = [k for k in range(len(self.weights_)) if k not in self.background_components_]
        self.dynamics_ = GMRDynamics(
            self.weights_, self.means_, self.covariances_, confidence_components=confidence
        )

    # -- read-out -------------------------------------------------------------------------

    @property
    def report(self) -> TrainingReport:
        return self.report_

    @property
    def attractors(self) -> np.ndarray:
        return self.attractors_

    @property
    def n_components(self) -> int:
        """K: the components EM learned (the far-field background ones not counted)."""
        return len(self.weights_) - len(self.background_components_)

    @property
    def dim(self) -> int:
        return self.attractors_.shape[1]

    def velocity(self, X: np.ndarray) -> np.ndarray:
        """f(X) for X of shape (n, d) or (d,)."""
        return self.dynamics_.velocity(X)

    def jacobian(self, X: np.ndarray) -> np.ndarray:
        return self.dynamics_.jacobian(X)

    def likelihood(self, X: np.ndarray) -> np.ndarray:
        """The confidence map: log of the largest unnormalised component density at X."""
        return self.dynamics_.log_max_density(X)

    def confident(self, X: np.ndarray, threshold: float | None = None) -> np.ndarray:
        """Where the model can still make a confident inference (likelihood above threshold)."""
        limit = self.options.confidence_threshold if threshold is None else threshold
        return self.likelihood(X) > limit

    def nearest_attractor(self, X: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(X)
        return np.linalg.norm(X[:, None] - self.attractors_[None], axis=2).argmin(axis=1)

    def rollout(self, start: np.ndarray, dt: float, steps: int) -> np.ndarray:
        """Positions from `start` ((d,) or (n, d)) by RK4: (steps + 1, d) or (steps + 1, n, d)."""
        x = np.array(start, dtype=float)
        if x.shape[-1] != self.dim:
            raise ValueError(f"start has dimension {x.shape[-1]}, the model {self.dim}")
        if dt <= 0 or steps < 0:
            raise ValueError(f"need dt > 0 and steps >= 0, got dt={dt}, steps={steps}")
        path = integrate_rk4(self.dynamics_.velocity, np.atleast_2d(x), dt, steps)
        return path[:, 0] if x.ndim == 1 else path

    # -- file -----------------------------------------------------------------------------

    def to_dict(self) -> dict:
        d = self.dim
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "dim": d,
            "n_components": self.n_components,
            "layout": f"each mean and covariance is over (x1..x{d}, v1..v{d})",
            "readout": "GMR of v on x over every component: f(x) = sum_k h_k(x) (A_k x + B_k)",
            "priors": self.weights_.tolist(),
            "means": self.means_.tolist(),
            "covariances": self.covariances_.tolist(),
            "attractors": self.attractors_.tolist(),
            "attractor_components": self.attractor_components_,
            "background_components": self.background_components_,
            "options": self.options.model_dump(mode="json"),
            "report": self.report_.to_dict(),
            "data_hash": self.data_hash_,
        }

    def dumps(self) -> str:
        """The model file's text, exactly what `save` writes."""
        return json.dumps(self.to_dict(), indent=1)

    def save(self, path: str | Path) -> None:
        """`dumps()` to `path`, atomically (`shared.files`)."""
        files.write_text(path, self.dumps())

    @classmethod
    def from_dict(cls, data: dict) -> StableDS:
        """The model a file's data describe; ModelFileError naming the first bad field."""
        check_model_data(data, FORMAT, FORMAT_VERSION)
        try:
            options = FitOptions.from_dict(data["options"])
        except OptionsError as error:
            raise ModelFileError(f"training options: {error}") from None
        model = cls(options)
        model.weights_ = np.array(data["priors"], dtype=float)
        model.means_ = np.array(data["means"], dtype=float)
        model.covariances_ = np.array(data["covariances"], dtype=float)
        model.attractors_ = np.array(data["attractors"], dtype=float).reshape(-1, data["dim"])
        model.attractor_components_ = [int(k) for k in data["attractor_components"]]
        model.background_components_ = [int(k) for k in data["background_components"]]
        try:
            model.report_ = TrainingReport.from_dict(data["report"])
        except (TypeError, ValueError) as error:
            raise ModelFileError(f"report: malformed ({error})") from None
        model.data_hash_ = data["data_hash"]
        model._build()
        return model


def fit(
    demos: Sequence[Demonstration],
    options: FitOptions | None = None,
    targets: np.ndarray | None = None,
    labels: Sequence[int] | None = None,
    progress: Progress | None = None,
    on_attempt: AttemptHook | None = None,
) -> StableDS:
    """Learn a stable DS from demonstrations with the Table III loop.

    `progress` gets one line per step; `on_attempt` each attempt with its verdict.
    """
    return StableDS(options).fit(demos, targets, labels, progress, on_attempt)


def load_model(path: str | Path) -> StableDS:
    """The model in a file; ModelFileError naming the file and the problem."""
    path = Path(path)
    if path.is_dir():
        raise ModelFileError(f"{path}: is a folder, not a model file")
    if path.exists() and not path.is_file():
        raise ModelFileError(f"{path}: not a regular file (a pipe or a device)")
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ModelFileError(f"{path}: no such file") from None
    except OSError as error:
        raise ModelFileError(f"{path}: {error.strerror}") from None
    return loads_model(raw, source=str(path))


def loads_model(content: str | bytes, source: str = "model") -> StableDS:
    """A model from the content of its file (as served over the bus or HTTP)."""
    raw = content.encode() if isinstance(content, str) else content
    try:
        data = json.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise ModelFileError(f"{source}, line {line}: not UTF-8 text ({error.reason})") from None
    except json.JSONDecodeError as error:
        raise ModelFileError(f"{source}, line {error.lineno}: not JSON ({error.msg})") from None
    except RecursionError:
        raise ModelFileError(f"{source}: not JSON (nested too deeply)") from None
    try:
        return StableDS.from_dict(data)
    except (KeyError, TypeError, ValueError) as error:
        if isinstance(error, ModelFileError):
            raise ModelFileError(f"{source}: {error}") from None
        raise ModelFileError(f"{source}: malformed model file ({error!r})") from None


__all__ = ["DemoError", "ModelFileError", "StableDS", "fit", "load_model", "loads_model"]
