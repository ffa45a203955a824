"""Dynamic Movement Primitives: the baseline the paper compares with (Sec. V-G, Table VI).

The formulation of Hoffmann et al. 2009 / Pastor et al. 2009, Eqs. A-I-3 to A-I-5:

    tau v_dot = K (g - x) - D v - K (g - x0) s + K f(s)        (A-I-3, per degree of freedom)
    tau x_dot = v
    f(s) = sum_i psi_i(s) w_i s / sum_i psi_i(s)                 (A-I-4)
    psi_i(s) = exp(-h_i (s - c_i)^2)
    tau s_dot = -alpha_s s,  s(0) = 1                            (A-I-5)

(Table VI prints psi_i with a positive exponent, a typo: the basis functions are Gaussians.)
One transformation system per degree of freedom, all driven by one canonical system; the
forcing term of each degree of freedom is fitted by locally weighted regression (LWR) on the
phase s; D = 2 sqrt(K), critically damped. The goal g may be changed at any time during a
rollout; the phase is never re-indexed (as in the paper's comparison, footnote 12).

Several demonstrations (Sec. V-G4): each is mapped onto the common phase with its own duration
and their target forces are pooled into one LWR fit, i.e. the forcing profile is their
average in phase; the paper's observation that DMP then averages shapes rather than learning
a state-space dependency holds.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from shared import files
from shared.ds.model_file import ModelFileError

FORMAT = "attractor.dmp"
FORMAT_VERSION = 1
PARAMETERS = (
    "n_basis",
    "stiffness",
    "damping",
    "alpha_s",
    "width_overlap",
    "regularization",
    "int_dt",
)

ArrayLike = np.ndarray | Sequence[float]
GoalSchedule = Callable[[float], ArrayLike]


def _as_trajectory(X: ArrayLike) -> np.ndarray:
    X = np.asarray(X, dtype=float)
    if X.ndim == 1:
        X = X[:, None]
    if X.ndim != 2 or X.shape[0] < 3:
        raise ValueError(f"a demonstration must be (n >= 3, d); got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("a demonstration contains NaN or infinite values")
    return X


class DMP:
    """A discrete DMP (Hoffmann et al. 2009 form) for d degrees of freedom.

    Parameters
    ----------
    n_basis : number of Gaussian basis functions of the forcing term, per degree of freedom.
    stiffness : K of Eq. A-I-3 (the same for every degree of freedom).
    damping : D; None gives critical damping, D = 2 sqrt(K).
    alpha_s : decay of the canonical system; s(tau) = exp(-alpha_s).
    width_overlap : each basis function has this value at its neighbours' centres.
    regularization : ridge term added to the LWR denominators (relative to their mean).
    int_dt : largest internal integration step (seconds); rollouts sub-step to it.

    Learned attributes (after `fit`)
    --------------------------------
    weights_ : (n_basis, d) LWR weights w_i per degree of freedom.
    centers_, widths_ : (n_basis,) c_i and h_i in phase.
    tau_ : the demonstration's duration (the mean over demonstrations).
    x0_, goal_ : (d,) start and end of the (first) demonstration.
    n_dims_ : d.
    fit_error_ : RMS of the forcing-term fit over the training samples.
    """

    def __init__(
        self,
        n_basis: int = 50,
        stiffness: float = 150.0,
        damping: float | None = None,
        alpha_s: float = float(np.log(100.0)),
        width_overlap: float = 0.5,
        regularization: float = 1e-10,
        int_dt: float = 1e-3,
    ) -> None:
        self.n_basis = n_basis
        self.stiffness = stiffness
        self.damping = damping
        self.alpha_s = alpha_s
        self.width_overlap = width_overlap
        self.regularization = regularization
        self.int_dt = int_dt

    # ------------------------------------------------------------------ parameters
    @property
    def damping_(self) -> float:
        return 2.0 * np.sqrt(self.stiffness) if self.damping is None else float(self.damping)

    def _basis(self) -> tuple[np.ndarray, np.ndarray]:
        if self.n_basis < 2:
            raise ValueError(f"n_basis must be at least 2, got {self.n_basis}")
        # Centres equally spaced in time over [0, tau], hence exponentially spaced in phase.
        centers = np.exp(-self.alpha_s * np.linspace(0.0, 1.0, self.n_basis))
        gaps = np.abs(np.diff(centers))
        gaps = np.append(gaps, gaps[-1])
        widths = -np.log(self.width_overlap) / gaps**2
        return centers, widths

    def phase(self, t: ArrayLike, tau: float | None = None) -> np.ndarray:
        """s(t) = exp(-alpha_s t / tau), the solution of Eq. A-I-5."""
        tau = self.tau_ if tau is None else tau
        return np.exp(-self.alpha_s * np.asarray(t, dtype=float) / tau)

    def _psi(self, s: np.ndarray) -> np.ndarray:
        """Normalised basis activations, (n, n_basis)."""
        s = np.atleast_1d(s)
        psi = np.exp(-self.widths_ * (s[:, None] - self.centers_) ** 2)
        return psi / np.maximum(psi.sum(axis=1, keepdims=True), 1e-300)

    def forcing(self, s: ArrayLike) -> np.ndarray:
        """f(s) of Eq. A-I-4, shape (n, d) for n phases."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        return s[:, None] * (self._psi(s) @ self.weights_)

    # ------------------------------------------------------------------ learning
    def target_forcing(self, t: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The forcing f_target(s) that makes Eq. A-I-3 reproduce X(t) exactly; (s, F)."""
        t = np.asarray(t, dtype=float) - float(t[0])
        tau = float(t[-1])
        K, D = self.stiffness, self.damping_
        Xd = np.gradient(X, t, axis=0)
        Xd[-1] = 0.0
        Xdd = np.gradient(Xd, t, axis=0)
        Xdd[-1] = 0.0
        s = self.phase(t, tau)
        x0, g = X[0], X[-1]
        # tau v_dot = tau^2 x_ddot, v = tau x_dot.
        F = (tau**2 * Xdd + D * tau * Xd) / K - (g - X) + (g - x0) * s[:, None]
        return s, F

    def fit(
        self,
        X: ArrayLike | Sequence[ArrayLike],
        t: ArrayLike | Sequence[ArrayLike] | None = None,
        dt: float | None = None,
    ) -> DMP:
        """Fit the forcing term to one demonstration X (n, d), or pool several (a list).

        Times: `t` (one array per demonstration) or a constant step `dt`.
        """
        demos = [X] if isinstance(X, np.ndarray) and np.ndim(X) <= 2 else list(X)
        demos = [_as_trajectory(x) for x in demos]
        if t is None:
            if dt is None:
                raise ValueError("give the time stamps t or the sample step dt")
            times = [np.arange(x.shape[0]) * float(dt) for x in demos]
        elif len(demos) == 1 and np.ndim(t) == 1:
            times = [np.asarray(t, dtype=float)]
        else:
            times = [np.asarray(ti, dtype=float) for ti in t]
        if len(times) != len(demos):
            raise ValueError(f"{len(times)} time arrays for {len(demos)} demonstrations")
        dims = {x.shape[1] for x in demos}
        if len(dims) != 1:
            raise ValueError(f"demonstrations of different dimensions: {sorted(dims)}")
        for x, ti in zip(demos, times, strict=True):
            if ti.shape != (x.shape[0],) or np.any(np.diff(ti) <= 0):
                raise ValueError("time stamps must be increasing, one per sample")

        self.centers_, self.widths_ = self._basis()
        phases, forces = zip(
            *(self.target_forcing(ti, x) for ti, x in zip(times, demos, strict=True)), strict=True
        )
        s = np.concatenate(phases)
        F = np.concatenate(forces)
        # LWR: one weighted least-squares line through the origin per basis function,
        # f ~ w_i s with weights psi_i(s) (Atkeson & Moore 1996; Ijspeert et al. 2013).
        psi = np.exp(-self.widths_ * (s[:, None] - self.centers_) ** 2)  # (n, B)
        num = psi.T @ (s[:, None] * F)  # (B, d)
        den = psi.T @ (s**2)  # (B,)
        den = den + self.regularization * max(float(den.mean()), 1e-300)
        self.weights_ = num / den[:, None]
        self.n_dims_ = demos[0].shape[1]
        self.tau_ = float(np.mean([ti[-1] - ti[0] for ti in times]))
        self.x0_ = demos[0][0].copy()
        self.goal_ = demos[0][-1].copy()
        self.fit_error_ = float(np.sqrt(np.mean((self.forcing(s) - F) ** 2)))
        return self

    # ------------------------------------------------------------------ dynamics
    def acceleration(
        self, x: np.ndarray, v: np.ndarray, s: np.ndarray, x0: np.ndarray, g: np.ndarray, tau: float
    ) -> np.ndarray:
        """v_dot of Eq. A-I-3 for a batch: x, v, x0, g of shape (n, d), s of shape (n,)."""
        K, D = self.stiffness, self.damping_
        f = self.forcing(s)
        return (K * (g - x) - D * v - K * (g - x0) * s[:, None] + K * f) / tau

    def _integrate(self, state: dict, dt: float) -> None:
        """Advance a batch state by dt with semi-implicit Euler sub-steps of at most int_dt."""
        n_sub = max(1, int(np.ceil(dt / self.int_dt - 1e-9)))
        h = dt / n_sub
        tau = state["tau"]
        for _ in range(n_sub):
            s = self.phase(state["t"], tau) * np.ones(state["x"].shape[0])
            a = self.acceleration(state["x"], state["v"], s, state["x0"], state["g"], tau)
            state["v"] = state["v"] + h * a
            state["x"] = state["x"] + h * state["v"] / tau
            state["t"] += h

    def _check_fitted(self) -> None:
        if not hasattr(self, "weights_"):
            raise RuntimeError("this DMP is not fitted yet; call fit() first")

    def rollout(
        self,
        x0: ArrayLike | None = None,
        goal: ArrayLike | GoalSchedule | None = None,
        *,
        dt: float = 0.01,
        duration: float | None = None,
        tau: float | None = None,
        v0: ArrayLike | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Integrate from x0 (d,) or a batch (n, d); returns (t (T,), X, Xd) of (T, d) or (n, T, d).

        `goal` is a fixed (d,) / (n, d) goal, or a function of time returning one (the goal
        moved online; the phase keeps running, never re-indexed). `tau` rescales time
        (default: the demonstration's duration); `duration` defaults to 1.5 tau.
        """
        self._check_fitted()
        tau = self.tau_ if tau is None else float(tau)
        duration = 1.5 * tau if duration is None else float(duration)
        x0 = self.x0_ if x0 is None else x0
        single = np.ndim(x0) == 1
        x0 = np.atleast_2d(np.asarray(x0, dtype=float))
        n = x0.shape[0]
        schedule = goal if callable(goal) else None

        def goal_at(time: float) -> np.ndarray:
            value = self.goal_ if goal is None else (schedule(time) if schedule else goal)
            return np.broadcast_to(np.asarray(value, dtype=float), x0.shape).copy()

        v = (
            np.zeros_like(x0)
            if v0 is None
            else np.broadcast_to(tau * np.asarray(v0, float), x0.shape)
        )
        state = {
            "t": 0.0,
            "x": x0.copy(),
            "v": np.array(v, dtype=float),
            "x0": x0.copy(),
            "tau": tau,
        }
        n_steps = int(round(duration / dt))
        X = np.empty((n_steps + 1, n, self.n_dims_))
        V = np.empty_like(X)
        X[0], V[0] = state["x"], state["v"] / tau
        for k in range(n_steps):
            state["g"] = goal_at(state["t"])
            self._integrate(state, dt)
            X[k + 1], V[k + 1] = state["x"], state["v"] / tau
        t = np.arange(n_steps + 1) * dt
        X, V = np.transpose(X, (1, 0, 2)), np.transpose(V, (1, 0, 2))
        return (t, X[0], V[0]) if single else (t, X, V)

    # ------------------------------------------------------------------ closed loop
    def reset(
        self, x0: ArrayLike | None = None, goal: ArrayLike | None = None, tau: float | None = None
    ) -> DMP:
        """Start a closed-loop run at x0 (phase s = 1, at rest)."""
        self._check_fitted()
        x0 = np.asarray(self.x0_ if x0 is None else x0, dtype=float).reshape(1, -1)
        self._state = {
            "t": 0.0,
            "x": x0.copy(),
            "v": np.zeros_like(x0),
            "x0": x0.copy(),
            "g": np.asarray(self.goal_ if goal is None else goal, dtype=float)
            .reshape(1, -1)
            .copy(),
            "tau": self.tau_ if tau is None else float(tau),
        }
        return self

    def set_goal(self, goal: ArrayLike) -> None:
        """Move the goal online (x0 and the phase are kept)."""
        self._state["g"] = np.asarray(goal, dtype=float).reshape(1, -1).copy()

    def set_start(self, x0: ArrayLike) -> None:
        """Re-express the start x0 (the goal and the phase are kept): the closed loop runs
        in a target's frame, so a start fixed in the world moves in it when the target does."""
        self._state["x0"] = np.asarray(x0, dtype=float).reshape(1, -1).copy()

    def step(self, dt: float, x: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Advance the closed-loop run by dt; returns the commanded (position, velocity).

        If the measured position `x` is given it replaces the internal one first (the robot
        was pushed); the phase still runs on the clock alone.
        """
        if not hasattr(self, "_state"):
            self.reset()
        if x is not None:
            self._state["x"] = np.asarray(x, dtype=float).reshape(1, -1).copy()
        self._integrate(self._state, float(dt))
        return self._state["x"][0].copy(), self._state["v"][0] / self._state["tau"]

    @property
    def phase_(self) -> float:
        """The current phase of the closed-loop run."""
        return float(self.phase(self._state["t"], self._state["tau"]))

    # ------------------------------------------------------------------ file
    def to_dict(self) -> dict:
        """The DMP file's content: plain JSON, every parameter and learned array."""
        self._check_fitted()
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "equations": "Hoffmann et al. 2009 / Pastor et al. 2009 (paper Table VI, A-I-3..5)",
            **{name: getattr(self, name) for name in PARAMETERS},
            "n_dims": int(self.n_dims_),
            "tau": self.tau_,
            "x0": self.x0_.tolist(),
            "goal": self.goal_.tolist(),
            "centers": self.centers_.tolist(),
            "widths": self.widths_.tolist(),
            "weights": self.weights_.tolist(),
            "fit_error": self.fit_error_,
        }

    def save(self, path: str | Path) -> None:
        """The DMP file (indent 1, no final newline), atomically (`shared.files`)."""
        files.write_json(path, self.to_dict(), newline=False)

    @classmethod
    def from_dict(cls, data: Any) -> DMP:
        """The DMP a file's data describe; ModelFileError naming the first bad field."""
        if not isinstance(data, Mapping):
            raise ModelFileError("holds JSON that is not an object (a DMP)")
        if data.get("format") != FORMAT:
            raise ModelFileError(f"not an Attractor DMP file (format {data.get('format')!r})")
        if data.get("format_version") != FORMAT_VERSION:
            raise ModelFileError(
                f"DMP format version {data.get('format_version')!r}; this reads {FORMAT_VERSION}"
            )
        params = {}
        for name in PARAMETERS:
            value = data.get(name)
            if name == "damping" and value is None:
                params[name] = None
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ModelFileError(f"{name}: must be a number, got {value!r}")
            params[name] = int(value) if name == "n_basis" else float(value)
        dmp = cls(**params)
        d = data.get("n_dims")
        if type(d) is not int or d < 1:
            raise ModelFileError(f"n_dims: must be an integer >= 1, got {d!r}")
        b = params["n_basis"]
        dmp.n_dims_ = d
        dmp.tau_ = float(_field(data, "tau", ()))
        if not dmp.tau_ > 0:
            raise ModelFileError(f"tau: must be positive, got {dmp.tau_}")
        dmp.x0_ = _field(data, "x0", (d,))
        dmp.goal_ = _field(data, "goal", (d,))
        dmp.centers_ = _field(data, "centers", (b,))
        dmp.widths_ = _field(data, "widths", (b,))
        dmp.weights_ = _field(data, "weights", (b, d))
        dmp.fit_error_ = float(_field(data, "fit_error", ()))
        return dmp


def _field(data: Mapping, name: str, shape: tuple[int, ...]) -> np.ndarray:
    if name not in data:
        raise ModelFileError(f"{name}: missing")
    try:
        array = np.array(data[name], dtype=float)
    except (TypeError, ValueError):
        raise ModelFileError(f"{name}: not an array of numbers") from None
    if array.shape != shape:
        raise ModelFileError(f"{name}: expected shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ModelFileError(f"{name}: has NaN or infinite values")
    return array


def load_dmp(path: str | Path) -> DMP:
    """The DMP in a file; ModelFileError naming the file and the problem."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8-sig"))
    except FileNotFoundError:
        raise ModelFileError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ModelFileError(f"{path}: is a folder, not a DMP file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ModelFileError(f"{path}: cannot be read ({error})") from None
    except json.JSONDecodeError as error:
        raise ModelFileError(f"{path}, line {error.lineno}: not JSON ({error.msg})") from None
    try:
        return DMP.from_dict(data)
    except ModelFileError as error:
        raise ModelFileError(f"{path}: {error}") from None


def fit_dmp(demos: Sequence, demo: int | None = None, **params: Any) -> DMP:
    """A DMP from demonstrations (shared.ds.Demonstration): from demos[demo] alone (the
    paper's comparison) or, with None, from all of them pooled (Sec. V-G4). Its goal is
    the mean of the demonstrations' end points, the attractor a learned model takes."""
    demos = list(demos)
    if demo is not None and not 0 <= demo < len(demos):
        raise ValueError(f"no demonstration {demo}: there are {len(demos)} (0 to {len(demos) - 1})")
    chosen = demos if demo is None else [demos[demo]]
    dmp = DMP(**params).fit([d.x for d in chosen], [d.t for d in chosen])
    dmp.goal_ = np.mean([d.x[-1] for d in demos], axis=0)
    return dmp
