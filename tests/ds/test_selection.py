"""The choice of K by held-out demonstrations (selection.py)."""

from __future__ import annotations

import numpy as np

from shared.ds import Demonstration, FitOptions
from shared.ds.demos import stack
from shared.ds.selection import held_out_k
from tests.support.curves import curve_demos


def _held_out(demos: list[Demonstration], target: np.ndarray) -> tuple[int | None, dict]:
    def joint(subset, _groups):
        X, V = stack(subset)
        return np.hstack([X, V])

    fixed = np.concatenate([target, np.zeros_like(target)])[None]
    return held_out_k(
        demos,
        [0] * len(demos),
        range(2, 8),
        joint,
        fixed,
        FitOptions(),
        np.random.default_rng(3),
    )


def test_the_held_out_k_does_not_depend_on_the_units_of_an_axis():
    """An axis in units 1000x larger (System 2 of Table IV spans 360 against 4) must not
    decide K alone: the error is measured per axis in that axis's demonstrated speed."""
    target = np.array([1.0, -2.0])
    demos = curve_demos(target, n=5, seed=4)
    scale = np.array([1000.0, 1.0])
    scaled = [Demonstration(t=d.t, x=d.x * scale, v=d.velocities * scale) for d in demos]

    k, errors = _held_out(demos, target)
    k_scaled, errors_scaled = _held_out(scaled, target * scale)

    assert k is not None
    assert k_scaled == k
    assert errors_scaled.keys() == errors.keys()
    for key, error in errors.items():
        assert np.isclose(errors_scaled[key], error, rtol=1e-4)
