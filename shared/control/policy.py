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
# The model's share rises from 0 at the confidence threshold to 1 this many nats above it.
# At 1 nat the blend was thinner than a 6 mm tick at the edge of a narrow tube (HOAP-3:
# running to fallback in one tick), and a slowed arm left the unslowed path by 4 cm; at 4
# both stay within 6 mm. The demonstrations lie 9 to 20 nats above: the model drives them.
BLEND_NATS = 4.0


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
    weight: np.ndarray  # (n,) the model's share of the velocity, 0..1 (the rest: fallback)

    @property
    def usable(self) -> np.ndarray:
        return self.inside & self.confident


class DSPolicy:
    """One model, prepared once (off the loop thread) and then only read."""

    autonomous = True  # a field of position only: the loop may evaluate it anywhere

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
        self.provenance = None  # a ModelProvenance, set by whoever loaded the model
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

        With the fallback rule the velocity blends the model and the attractor's linear
        system, by a weight that rises smoothly from 0 on C's faces and at the confidence
        threshold to 1 a reentry margin inside C and REENTRY_NATS above the threshold. Both
        fields lead to the same attractor; the mixture is not proven to (the learned flows
        need not decrease |x - x*|^2: the KATANA's lifts the brick first), which is why
        the controller watches the progress. A switch between them made the path depend on
        where the 50 Hz ticks fell (a slowed arm once switched where the unslowed one did
        not, 35 mm off).

        `strict` rows (those already outside) count as inside only well within C (the box
        shrunk by `reentry_margin` of its extent on each side) and above the threshold
        by `REENTRY_NATS`: with the stop rule, without this margin, a model whose flow
        leaves C near a face would start and stop at that face for ever.
        """
        X = np.asarray(X_local, dtype=float)
        strict = np.zeros(len(X), dtype=bool) if strict is None else np.asarray(strict)
        depth = self._depth(X)  # in units of the reentry margin; < 0 outside the box
        inside = depth >= np.where(strict, 1.0, 0.0)
        log_density = self.model.likelihood(X)
        above = log_density - self.threshold  # nats
        confident = above > np.where(strict, REENTRY_NATS, 0.0)
        if self.outside is OutsidePolicy.FALLBACK:
            weight = _smoothstep(depth) * _smoothstep(above / BLEND_NATS)
        else:
            weight = (inside & confident).astype(float)
        V = np.zeros_like(X)
        used = weight > 0.0
        if used.any():
            V[used] = self.model.velocity(X[used])
        fallback = (weight < 1.0) & (self.outside is OutsidePolicy.FALLBACK)
        if fallback.any():
            w = weight[fallback, None]
            V[fallback] = w * V[fallback] + (1.0 - w) * self.fallback_velocity(X[fallback])
        far = np.linalg.norm(X - self.goal, axis=1) > self.stall_radius
        stalled = (weight == 1.0) & far & (np.linalg.norm(V, axis=1) < self.stall_speed)
        return PolicyOutput(V, inside, confident, fallback, stalled, weight)

    def _depth(self, X: np.ndarray) -> np.ndarray:
        """How deep inside the box C each point lies, in units of `reentry_margin` of the
        box's extent (0 on a face, 1 a margin inside, negative outside; inf: no box)."""
        if self.region is None:
            return np.full(len(X), np.inf)
        lower, upper = self.region
        margin = np.maximum(self.reentry_margin * (upper - lower), 1e-12)
        return (np.minimum(X - lower, upper - X) / margin).min(axis=1)

    def begin(self, frame, x_local: np.ndarray, restart: bool) -> None:
        """Before a driving tick: nothing to do, a learned flow has no clock (a DMP does)."""

    def fallback_velocity(self, X_local: np.ndarray) -> np.ndarray:
        """The attractor component's linear system, x_dot = A* (x - x*), at (n, 3) points."""
        return (np.asarray(X_local, dtype=float) - self.goal) @ self.A_fallback.T


def _smoothstep(s: np.ndarray) -> np.ndarray:
    """0 below 0, 1 above 1, 3 s^2 - 2 s^3 between: a blend with no kink at either end."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def limit_speed(
    V: np.ndarray, speed_factor: float | np.ndarray, max_speed: float | np.ndarray
) -> np.ndarray:
    """Scale velocities (n, 3) by the factor, then clamp each one's norm, keeping direction.
    The factor and the limit may be (n, 1) columns: one per velocity (per robot)."""
    V = np.asarray(V, dtype=float) * speed_factor
    speed = np.linalg.norm(V, axis=-1, keepdims=True)
    return V * np.minimum(1.0, max_speed / np.maximum(speed, 1e-300))
