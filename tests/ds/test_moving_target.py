"""A learned system run towards a moving target, in the target's frame."""

import numpy as np
import pytest

from shared.ds.moving_target import rollout_towards, velocity_towards


def test_a_target_at_the_attractor_gives_the_model_own_rollout(curve_model):
    start = np.array([4.0, 3.0])
    here = curve_model.attractors[0]
    path = rollout_towards(curve_model, start, lambda t: here, dt=0.02, steps=300)
    assert np.array_equal(path, curve_model.rollout(start[None], dt=0.02, steps=300)[:, 0])


def test_a_moved_target_moves_the_whole_flow(curve_model):
    offset = np.array([1.5, -0.5])
    target = curve_model.attractors[0] + offset
    start = np.array([[4.0, 3.0], [3.0, 4.0]])
    path = rollout_towards(curve_model, start, lambda t: target, dt=0.02, steps=400)
    assert path.shape == (401, 2, 2)
    shifted = curve_model.rollout(start - offset, dt=0.02, steps=400) + offset
    np.testing.assert_allclose(path, shifted, atol=1e-9)
    assert np.linalg.norm(path[-1] - target, axis=1).max() < 0.02
    np.testing.assert_allclose(
        velocity_towards(curve_model, start, target), curve_model.velocity(start - offset)
    )


def test_a_target_moving_during_the_motion_is_reached(curve_model):
    a = curve_model.attractors[0]

    def goal(t: float) -> np.ndarray:  # slides 1 unit sideways over the first second
        return a + np.array([min(t, 1.0), 0.0])

    path = rollout_towards(curve_model, np.array([4.0, 3.0]), goal, dt=0.02, steps=500)
    assert np.linalg.norm(path[-1] - goal(10.0)) < 0.02
    with pytest.raises(ValueError, match="dimension"):
        rollout_towards(curve_model, np.zeros(3), goal, dt=0.02, steps=5)
