import numpy as np
import pytest

from shared.ds.region import Box, RegionOptions, boundary_mesh, verify_region


def double_well(X):
    """Gradient flow of (x1^2 - 1)^2 + x2^2: stable points (-1, 0) and (1, 0)."""
    return np.column_stack([-4 * X[:, 0] * (X[:, 0] ** 2 - 1), -2 * X[:, 1]])


def run(field, attractor, data, options=None):
    return verify_region(
        field,
        np.atleast_2d(attractor),
        0,
        data,
        data[:2],
        typical_speed=1.0,
        dt_max=0.05,
        options=options or RegionOptions(),
        rng=np.random.default_rng(0),
    )


def test_boundary_mesh_lies_on_the_boundary():
    box = Box(np.array([0.0, -1.0, 2.0]), np.array([1.0, 1.0, 5.0]))
    mesh = boundary_mesh(box, 5, 1000, False, np.random.default_rng(0))
    assert len(mesh) == 5**3 - 3**3
    on_face = np.isclose(mesh, box.lower) | np.isclose(mesh, box.upper)
    assert on_face.any(axis=1).all()
    assert len(boundary_mesh(box, 5, 1000, True, np.random.default_rng(0))) == 125
    sampled = boundary_mesh(box, 50, 200, False, np.random.default_rng(0))
    assert len(sampled) == 200 and box.contains(sampled).all()


def test_a_globally_stable_linear_field_passes_with_the_whole_initial_box():
    data = np.random.default_rng(0).uniform(-1, 1, size=(200, 2)) + [3.0, 0.0]
    attractor = np.array([3.0, 0.0])
    report = run(lambda X: -(X - attractor), attractor, data, RegionOptions(expansion=0.5))
    assert report.passed and report.converged_fraction == 1.0
    assert report.shrinks == 0
    assert report.volume_ratio == pytest.approx(4.0, rel=1e-6)
    assert report.spurious_attractors == []


def test_a_spurious_attractor_among_the_data_is_found_and_located():
    data = np.column_stack([np.linspace(-1.5, 1.5, 100), np.linspace(-0.5, 0.5, 100)])
    report = run(double_well, np.array([1.0, 0.0]), data)
    assert not report.passed
    assert "spurious attractor" in report.failure
    found = np.array(report.spurious_attractors)
    assert np.min(np.linalg.norm(found - [-1.0, 0.0], axis=1)) < 0.05


def test_region_shrinks_away_from_a_spurious_attractor_outside_the_data():
    # Data only around the right well: C shrinks from the left until the other well is out.
    data = np.column_stack([np.linspace(0.4, 1.6, 100), np.linspace(-0.5, 0.5, 100)])
    report = run(double_well, np.array([1.0, 0.0]), data, RegionOptions(expansion=1.0))
    assert report.passed, report.failure
    assert report.lower[0] > 0.0  # the left face moved right of the ridge at x1 = 0
    assert report.upper[0] == pytest.approx(report.initial_upper[0])  # the right did not move
    assert report.volume_ratio > 1.0
    assert any(np.linalg.norm(np.array(p) - [-1, 0]) < 0.05 for p in report.spurious_attractors)


def test_a_diverging_field_fails_with_starts_that_left():
    data = np.random.default_rng(0).uniform(-1, 1, size=(50, 2))
    report = run(lambda X: X, np.zeros(2), data)
    assert not report.passed
    assert report.counts["left"] > 0 or report.demo_starts_failed
