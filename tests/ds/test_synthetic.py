import numpy as np
import pytest

from shared.ds.synthetic import random_rotations, rotate_around_target


@pytest.mark.parametrize("dim", [1, 2, 3, 5])
def test_rotations_are_orthogonal(dim):
    R = random_rotations(dim, 4, np.random.default_rng(0))
    assert R.shape == (4, dim, dim)
    assert np.allclose(R @ R.swapaxes(1, 2), np.eye(dim), atol=1e-12)


@pytest.mark.parametrize("dim", [2, 3, 4])
def test_rotated_samples_keep_distance_and_speed_and_radius(dim):
    rng = np.random.default_rng(1)
    X, V = rng.normal(size=(300, dim)), rng.normal(size=(300, dim))
    target = np.full(dim, 0.2)
    near = np.linalg.norm(X - target, axis=1) <= 1.0
    X_new, V_new = rotate_around_target(X, V, target, 1.0, 5, rng)
    assert len(X_new) == 5 * near.sum()
    radii = np.sort(np.linalg.norm(X_new - target, axis=1))
    expected = np.sort(np.tile(np.linalg.norm(X[near] - target, axis=1), 5))
    assert np.allclose(radii, expected)
    assert np.allclose(
        np.sort(np.linalg.norm(V_new, axis=1)), np.sort(np.tile(np.linalg.norm(V[near], axis=1), 5))
    )
    # Positions and velocities turn together: the angle between offset and velocity stays.
    cos_old = np.sum((X[near] - target) * V[near], axis=1)
    cos_new = np.sum((X_new - target) * V_new, axis=1).reshape(5, -1)
    assert np.allclose(cos_new, cos_old[None])


def test_nothing_near_the_target_gives_nothing():
    X_new, V_new = rotate_around_target(
        np.ones((5, 2)) * 10, np.ones((5, 2)), np.zeros(2), 1.0, 3, np.random.default_rng(0)
    )
    assert X_new.shape == (0, 2) and V_new.shape == (0, 2)
