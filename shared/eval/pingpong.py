"""Demonstrations for the paper's DMP comparison (Sec. V-G): a 2-D curved motion and a 3-D
ping-pong forehand.

No recording of the paper's iCub ping-pong task ships with it (the MATLAB material it cites is
not available here), so both sets are SYNTHESISED:

- `curved_2d`: a noise-free theoretical dynamics, as in the paper's Figs. 25 and 27: a stable
  node x_dot = A (x - x*) whose fast and slow eigen-directions make every trajectory swing
  round and arrive at the target along one direction (the slow eigenvector), the "strongly
  curved around the target" pattern of Sec. V-G1. Paths are exact (matrix exponential) from
  starts on an arc, timed so that the motion starts at rest (the speed ramps up over about
  0.3 s, as a demonstrator's does; a DMP, a second-order system, starts at rest).
- `pingpong_3d`: a forehand reach that stops at the ball (the velocity is zero at the target,
  as in the paper's and the original DMP paper's task), in metres, in the ball's frame (the
  paper encodes the task in the target's frame, Fig. 23a). The hand starts back and low on the
  right, swings out sideways and forward in an arc and arrives at the ball from the side and
  slightly from below. Each demonstration has its own start, duration, swing amplitude and a
  smooth random deviation (a human teacher is not repeatable), plus 0.2 mm of sensor noise,
  so DMP's single-demonstration fit also fits noise (the paper's Fig. 28b).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.ds.demos import Demonstration
from shared.motion.profiles import min_jerk, smooth_noise

DATASETS = ("curved_2d", "pingpong_3d")

# 2-D node: fast eigenvalue -6 along (0.35, 1), slow -1.2 along (1, -0.25): a swing, then a
# slow arrival from the left-above, nearly horizontally.
_EIGVECS = np.array([[1.0, 0.35], [-0.25, 1.0]])
_EIGVALS = np.array([-1.2, -6.0])
CURVED_A = _EIGVECS @ np.diag(_EIGVALS) @ np.linalg.inv(_EIGVECS)


def curved_2d_field(X: np.ndarray, target: np.ndarray | None = None) -> np.ndarray:
    """The true velocity field of `curved_2d`, vectorised on (n, 2)."""
    target = np.zeros(2) if target is None else target
    return (np.atleast_2d(X) - target) @ CURVED_A.T


def curved_2d_trajectory(
    start: np.ndarray, dt: float = 0.01, tol: float = 0.02, onset: float = 0.3
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The exact path of the 2-D field from `start`, timed to start at rest: (t, x, v).

    x(t) = expm(A sigma(t)) x0 with sigma(t) = t - onset (1 - exp(-t / onset)): the path of
    the autonomous field, with the speed ramping up from zero over about `onset` seconds as a
    demonstrator's does. Sampled every dt until within tol of the target.
    """
    start = np.asarray(start, dtype=float)
    t = np.arange(0.0, 60.0, dt)
    sigma = t - onset * (1.0 - np.exp(-t / onset)) if onset > 0 else t
    coords = np.linalg.solve(_EIGVECS, start)  # start in the eigenbasis
    X = (np.exp(np.outer(sigma, _EIGVALS)) * coords) @ _EIGVECS.T
    inside = np.nonzero(np.linalg.norm(X, axis=1) < tol)[0]
    n = inside[0] + 1 if len(inside) else len(t)
    t, X = t[:n], X[:n]
    rate = 1.0 - np.exp(-t / onset) if onset > 0 else np.ones_like(t)
    V = rate[:, None] * (X @ CURVED_A.T)
    return t, X, V


def curved_2d(
    n_demos: int = 4, dt: float = 0.01, radius: float = 10.0, angles_deg=None
) -> list[Demonstration]:
    """Noise-free demonstrations of the 2-D curved motion, from starts on an arc."""
    angles = np.linspace(105.0, 165.0, n_demos) if angles_deg is None else np.asarray(angles_deg)
    demos = []
    for i, a in enumerate(np.radians(angles)):
        t, x, v = curved_2d_trajectory(radius * np.array([np.cos(a), np.sin(a)]), dt)
        x[-1] = 0.0  # end exactly at the target, at rest
        v[-1] = 0.0
        demos.append(Demonstration(t=t, x=x, v=v, label=i + 1))
    return demos


def pingpong_start(rng: np.random.Generator | None = None) -> np.ndarray:
    """A start of the forehand, relative to the ball: back (-x), right (-y), low (-z)."""
    base = np.array([-0.30, -0.25, -0.12])
    if rng is None:
        return base
    return base + rng.normal(scale=[0.03, 0.03, 0.02])


def pingpong_path(start: np.ndarray, p: np.ndarray, swing: float = 0.18) -> np.ndarray:
    """The nominal forehand path from `start` to the ball at the origin, p in [0, 1]."""
    start = np.asarray(start, dtype=float)
    # The swing goes out sideways (+y) and up; its derivative at p = 1 sets the arrival
    # direction: the hand comes at the ball from the side, a little from below.
    out = swing * np.array([0.2, 1.0, 0.45])
    bump = np.sin(np.pi * p) ** 1.5
    return (1 - p)[:, None] * start[None] + bump[:, None] * out[None]


def pingpong_3d(
    n_demos: int = 6, dt: float = 0.01, seed: int = 0, noise: float = 0.0002
) -> list[Demonstration]:
    """Synthetic 3-D ping-pong forehand demonstrations ending at rest at the ball (origin)."""
    rng = np.random.default_rng(seed)
    demos = []
    for i in range(n_demos):
        start = pingpong_start(rng)
        duration = rng.uniform(1.0, 1.3)
        t = np.arange(0.0, duration + 1e-9, dt)
        p = min_jerk(t / t[-1])
        x = pingpong_path(start, p, swing=rng.uniform(0.15, 0.21))
        x += smooth_noise(rng, p, 0.01)
        x[1:-1] += rng.normal(scale=noise, size=(len(t) - 2, 3))
        x[-1] = 0.0
        demos.append(Demonstration(t=t, x=x, label=i + 1))
    return demos


@dataclass
class ComparisonData:
    """One data set of the DMP comparison."""

    name: str
    title: str
    train: list[Demonstration]  # what our model learns from
    dmp_demo: Demonstration  # the one demonstration DMP learns from
    unseen: list[tuple[str, np.ndarray]]  # (what it is, reference path from an unseen start)
    extent: float  # the motion's size: tolerances are shares of it
    units: str


def comparison_data(name: str, seed: int = 0, quick: bool = False) -> ComparisonData:
    """The data set `name` (one of DATASETS); `quick` keeps fewer unseen starts."""
    if name == "curved_2d":
        demos = curved_2d(n_demos=4)
        radius = 10.0
        angles = (95.0, 175.0) if quick else (95.0, 175.0, 135.0)
        radii = (radius, radius) if quick else (radius, radius, 13.0)
        unseen = []
        for a, r in zip(angles, radii, strict=True):
            start = r * np.array([np.cos(np.radians(a)), np.sin(np.radians(a))])
            unseen.append((f"start at {a:.0f} deg, r={r:.0f}", curved_2d_trajectory(start)[1]))
        return ComparisonData(
            name, "(a) 2-D curved motion (noise-free)", demos, demos[1], unseen, radius, ""
        )
    if name == "pingpong_3d":
        demos = pingpong_3d(n_demos=6, seed=seed)
        held = demos[4:] if not quick else demos[4:5]
        unseen = [(f"held-out demonstration {d.label}", d.x) for d in held]
        # Starts outside the demonstrated area; the reference is the noise-free forehand
        # generator (the same one the demonstrations were drawn from) from that start.
        offsets = ((0.0, 0.10, 0.08), (-0.08, -0.10, 0.0))
        for off in offsets[: 1 if quick else 2]:
            start = pingpong_start() + np.array(off)
            p = min_jerk(np.linspace(0.0, 1.0, 121))
            unseen.append((f"unseen start {tuple(off)}", pingpong_path(start, p)))
        extent = float(np.linalg.norm(demos[0].x[0]))
        title = "(b) 3-D ping-pong forehand (synthetic, m)"
        return ComparisonData(name, title, demos[:4], demos[0], unseen, extent, "m")
    raise ValueError(f"unknown data set {name!r}; known: {', '.join(DATASETS)}")
