"""Motions nobody tuned the core for, learned through `attractor fit`, scored from unseen starts.

Each system is a known stable flow (2-D to 4-D: curved, spiralling, with coupled axes)
around a target away from the origin. Demonstrations from a few starts are written as CSV
and learned by the CLI with its defaults; the model is then rolled out from starts it never
saw (between neighbouring demonstration starts) and compared with the true flow from the
same starts by DTW. Measured at b2b38ce (mean / worst share of the extent): spiral_2d
0.000 / 0.000 (K = 2: the flow is linear), bent_2d 0.021 / 0.053, coupled_3d 0.030 / 0.033,
helix_4d 0.017 / 0.030. The tolerances are shares of the data's extent, the same for every
system, so a change that helps one motion by hurting another shows here.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest

from shared.cli.main import main
from shared.ds import Demonstration, load_model
from shared.ds.demos import save_demos
from shared.ds.rk4 import integrate_rk4
from shared.eval.trajectory_metrics import cut_at_arrival, dtw_distance

DT = 0.01
ARRIVAL = 0.01  # of the extent: a path ends where it comes this close to the target
# DTW distance per point of the true path, as a share of the extent: over the unseen starts
# on average, and from the worst one.
DTW_MEAN_TOLERANCE = 0.04
DTW_WORST_TOLERANCE = 0.08
END_TOLERANCE = 0.02  # of the extent, after twice the true path's duration


@dataclass(frozen=True)
class Motion:
    name: str
    flow: Callable[[np.ndarray], np.ndarray]  # about the origin; shifted to `target`
    starts: np.ndarray  # demonstration starts, relative to the target
    target: np.ndarray

    def velocity(self, X: np.ndarray) -> np.ndarray:
        return self.flow(np.asarray(X) - self.target)

    def path(self, start: np.ndarray, steps: int = 4000) -> np.ndarray:
        full = integrate_rk4(self.velocity, start[None], DT, steps)[:, 0]
        return cut_at_arrival(full, self.target, ARRIVAL * self.extent)

    @property
    def extent(self) -> float:
        return float(np.ptp(self.starts, axis=0).max())

    def unseen_starts(self) -> np.ndarray:
        """Midway between each demonstration start and its nearest neighbour, at the same
        distance from the target as the two: inside what the demonstrations cover, yet never
        a demonstrated start."""
        S = self.starts
        gaps = np.linalg.norm(S[:, None] - S[None], axis=2) + np.diag(np.full(len(S), np.inf))
        out = []
        for i, j in enumerate(gaps.argmin(axis=1)):
            mid = (S[i] + S[j]) / 2
            radius = (np.linalg.norm(S[i]) + np.linalg.norm(S[j])) / 2
            out.append(mid / np.linalg.norm(mid) * radius)
        return np.unique(np.round(np.array(out), 9), axis=0) + self.target


def _ring(n: int, radius: float, phase: float = 0.3) -> np.ndarray:
    angles = phase + 2 * np.pi * np.arange(n) / n
    return radius * np.column_stack([np.cos(angles), np.sin(angles)])


def _spiral(X):  # one and a half turns on the way in
    A = np.array([[-0.6, -2.5], [2.5, -0.6]])
    return X @ A.T


def _bent(X):  # x1 decays, x2 is pushed sideways by it: S-like curved approaches
    x1, x2 = X[..., 0], X[..., 1]
    return np.stack([-x1, -1.5 * x2 + 3.0 * np.sin(x1)], axis=-1)


def _coupled_3d(X):  # a spiral in (x1, x2) driving x3 through their product
    x1, x2, x3 = X[..., 0], X[..., 1], X[..., 2]
    return np.stack([-0.8 * x1 - 2 * x2, 2 * x1 - 0.8 * x2, -1.5 * x3 + 0.8 * x1 * x2], axis=-1)


def _helix_4d(X):  # two rotating planes, the second driven by the first
    A = np.array(
        [
            [-0.5, -2.0, 0.0, 0.0],
            [2.0, -0.5, 0.0, 0.0],
            [1.0, 0.0, -1.0, -1.5],
            [0.0, 1.0, 1.5, -1.0],
        ]
    )
    return X @ A.T


def _sphere(n: int, d: int, radius: float, seed: int) -> np.ndarray:
    """Starts spread over one side of a sphere (x1 > 0) by farthest-point sampling."""
    rng = np.random.default_rng(seed)
    cloud = rng.normal(size=(2000, d))
    cloud[:, 0] = np.abs(cloud[:, 0])
    cloud = radius * cloud / np.linalg.norm(cloud, axis=1, keepdims=True)
    picked = [0]
    for _ in range(n - 1):
        gap = np.linalg.norm(cloud[:, None] - cloud[picked][None], axis=2).min(axis=1)
        picked.append(int(gap.argmax()))
    return cloud[picked]


MOTIONS = [
    Motion("spiral_2d", _spiral, _ring(4, 2.0), np.array([1.0, -0.5])),
    Motion("bent_2d", _bent, _ring(5, 2.5, phase=0.1), np.array([-3.0, 2.0])),
    Motion("coupled_3d", _coupled_3d, _sphere(6, 3, 2.0, seed=1), np.array([0.5, 0.5, -1.0])),
    Motion("helix_4d", _helix_4d, _sphere(8, 4, 1.5, seed=2), np.array([0.0, 1.0, 0.0, -0.5])),
]


@pytest.mark.parametrize("motion", MOTIONS, ids=lambda m: m.name)
def test_unseen_starts_follow_the_true_flow(motion, tmp_path):
    demos = []
    for start in motion.starts + motion.target:
        path = motion.path(start)
        t = DT * np.arange(len(path))
        demos.append(Demonstration(t=t, x=path, v=motion.velocity(path)))
    save_demos(tmp_path / "demos.csv", demos, velocities=False)
    model_file = tmp_path / "model.json"
    target = ",".join(f"{v:g}" for v in motion.target)
    code = main(
        [
            "fit",
            str(tmp_path / "demos.csv"),
            "--out",
            str(model_file),
            f"--target={target}",
            "--quiet",
        ]
    )
    assert code == 0
    model = load_model(model_file)
    assert model.report.passed

    extent = motion.extent
    deviations = []
    for start in motion.unseen_starts():
        true = motion.path(start)
        learned = model.rollout(start, dt=DT, steps=2 * len(true))
        assert np.linalg.norm(learned[-1] - motion.target) < END_TOLERANCE * extent
        learned = cut_at_arrival(learned, motion.target, ARRIVAL * extent)
        deviations.append(dtw_distance(learned, true, window=None) / len(true) / extent)
    assert np.mean(deviations) < DTW_MEAN_TOLERANCE, deviations
    assert np.max(deviations) < DTW_WORST_TOLERANCE, deviations
