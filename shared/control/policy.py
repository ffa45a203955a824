"""A learned model made ready for the loop: read-out, region C, confidence, fallback.

The model's input is the end-effector position in the target's frame, as in training
(demonstrations recorded in the target's frame, `attractor demos-from-log`). The goal is
the model's first attractor in that frame: the origin when the demonstrations ended on
the target, a fixed offset from it when they ended beside it (the release point above a
container, say). At each point the policy says whether the model may be used:
inside its verified region C and above its confidence threshold (Eq. 18). Elsewhere it
either stops or, with `fallback`, drives with the attractor component's own linear system
x_dot = A* (x - x*), which is globally asymptotically stable when the symmetric part of
A* is negative definite: the Table III loop checks exactly that (Eq. 11-12).

Everything is batched: `evaluate` takes (n, 3) points that share this model.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from shared.ds.model import StableDS

CARTESIAN_DIM = 3
REENTRY_NATS = 1.0  # log-density margin above the threshold to count as back inside


class OutsidePolicy(StrEnum):
    STOP = "stop"
    FALLBACK = "fallback"


class UnsuitableModelError(ValueError):
    """A model that loads but cannot drive a Cartesian task; the message says why."""


@dataclass(frozen=True)
class PolicyOutput:
    velocity: np.ndarray  # (n, 3) in the target's frame; 0 where stopped
    inside: np.ndarray  # (n,) bool: inside region C (True when the model has none)
    confident: np.ndarray  # (n,) bool: confidence map above its threshold
    fallback: np.ndarray  # (n,) bool: driven by the linear system
    stalled: np.ndarray  # (n,) bool: the model nearly stops away from its goal

    @property
    def usable(self) -> np.ndarray:
        return self.inside & self.confident


class DSPolicy:
    """One model, prepared once (off the loop thread) and then only read."""

    def __init__(
        self,
        model: StableDS,
        label: str,
        outside: OutsidePolicy | str = OutsidePolicy.FALLBACK,
        confidence_threshold: float | None = None,
        reentry_margin: float = 0.1,
        stall_speed: float = 0.002,
        stall_radius: float = 0.01,
    ) -> None:
        if model.dim != CARTESIAN_DIM:
            raise UnsuitableModelError(
                f"model {label} has dimension {model.dim}; a Cartesian task needs {CARTESIAN_DIM}"
            )
        self.model = model
        self.label = label
        self.outside = OutsidePolicy(outside)
        self.reentry_margin = reentry_margin
        # Slower than stall_speed (m/s) farther than stall_radius (m) from the goal: a
        # spurious attractor, which the region check can miss when no verified start
        # flows into it.
        self.stall_speed = stall_speed
        self.stall_radius = stall_radius
        self.goal = np.asarray(model.attractors_[0], dtype=float)  # in the target's frame
        self.threshold = (
            model.options.confidence_threshold
            if confidence_threshold is None
            else float(confidence_threshold)
        )
        regions = model.report.regions
        self.region: tuple[np.ndarray, np.ndarray] | None = (
            (np.asarray(regions[0]["lower"]), np.asarray(regions[0]["upper"])) if regions else None
        )
        k = model.attractor_components_[0]
        self.A_fallback = np.array(model.dynamics_.A[k])
        top = float(np.linalg.eigvalsh(0.5 * (self.A_fallback + self.A_fallback.T)).max())
        self.fallback_stable = top < 0.0
        if self.outside is OutsidePolicy.FALLBACK and not self.fallback_stable:
            raise UnsuitableModelError(
                f"model {label}: its attractor's linear system is not stable "
                f"((A+A^T)/2 has eigenvalue {top:.3g}); use --outside stop"
            )

    def evaluate(self, X_local: np.ndarray, strict: np.ndarray | None = None) -> PolicyOutput:
        """Velocities in the target's frame at positions (n, 3) in the target's frame.

        `strict` rows (those already outside) count as inside only well within C (the box
        shrunk by `reentry_margin` of its extent on each side) and above the threshold
        by `REENTRY_NATS`: without this margin, a model whose flow leaves C near a face
        and the fallback that brings it back would take turns at that face for ever.
        """
        X = np.asarray(X_local, dtype=float)
        strict = np.zeros(len(X), dtype=bool) if strict is None else np.asarray(strict)
        if self.region is None:
            inside = np.ones(len(X), dtype=bool)
        else:
            lower, upper = self.region
            pad = np.where(strict[:, None], self.reentry_margin * (upper - lower), 0.0)
            inside = np.all((lower + pad <= X) & (upper - pad >= X), axis=1)
        confident = self.model.likelihood(X) > self.threshold + np.where(strict, REENTRY_NATS, 0.0)
        usable = inside & confident
        V = np.zeros_like(X)
        if usable.any():
            V[usable] = self.model.velocity(X[usable])
        far = np.linalg.norm(X - self.goal, axis=1) > self.stall_radius
        stalled = usable & far & (np.linalg.norm(V, axis=1) < self.stall_speed)
        fallback = ~usable & (self.outside is OutsidePolicy.FALLBACK)
        if fallback.any():
            V[fallback] = self.fallback_velocity(X[fallback])
        return PolicyOutput(V, inside, confident, fallback, stalled)

    def begin(self, frame, x_local: np.ndarray, restart: bool) -> None:
        """Before a driving tick: nothing to do, a learned flow has no clock (a DMP does)."""

    def fallback_velocity(self, X_local: np.ndarray) -> np.ndarray:
        """The attractor component's linear system, x_dot = A* (x - x*), at (n, 3) points."""
        return (np.asarray(X_local, dtype=float) - self.goal) @ self.A_fallback.T


def limit_speed(
    V: np.ndarray, speed_factor: float | np.ndarray, max_speed: float | np.ndarray
) -> np.ndarray:
    """Scale velocities (n, 3) by the factor, then clamp each one's norm, keeping direction.
    The factor and the limit may be (n, 1) columns: one per velocity (per robot)."""
    V = np.asarray(V, dtype=float) * speed_factor
    speed = np.linalg.norm(V, axis=-1, keepdims=True)
    return V * np.minimum(1.0, max_speed / np.maximum(speed, 1e-300))
