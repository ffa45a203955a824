import numpy as np
import pytest

from shared.ds.background import background_component
from shared.ds.gmr import GMRDynamics
from shared.ds.stability import check_attractor


def linear_field(A, attractor):
    """A one-component GMM whose GMR read-out is exactly A (x - x*)."""
    mean, cov = background_component(
        np.asarray(A, float), np.asarray(attractor, float), np.ones(2), 1.0
    )
    return GMRDynamics(np.array([1.0]), mean[None], cov[None])


@pytest.mark.parametrize(
    ("A", "paper", "jacobian"),
    [
        ([[-1.0, 0.0], [0.0, -2.0]], True, True),  # stable node
        ([[-1.0, 5.0], [0.0, -1.0]], False, True),  # Hurwitz, but (A + A^T)/2 is indefinite
        ([[-0.5, 2.0], [-2.0, -0.5]], True, True),  # stable focus
        ([[1.0, 0.0], [0.0, -1.0]], False, False),  # saddle
    ],
)
def test_known_linear_systems(A, paper, jacobian):
    attractor = np.array([0.5, -1.0])
    result = check_attractor(linear_field(A, attractor), attractor, 0)
    assert result.paper_condition is paper
    assert result.jacobian_stable is jacobian
    assert result.locally_stable is (paper and jacobian)
    assert np.allclose(
        sorted(result.symmetric_eigenvalues),
        np.linalg.eigvalsh(0.5 * (np.array(A) + np.array(A).T)),
    )
    assert np.allclose(
        sorted(result.jacobian_eigenvalues_real), sorted(np.linalg.eigvals(A).real), atol=1e-8
    )
    assert result.speed_at_attractor < 1e-12
    assert result.equilibrium_shift < 1e-9


def test_leak_from_another_component_shifts_the_equilibrium():
    attractor = np.zeros(2)
    m0, c0 = background_component(-np.eye(2), attractor, np.ones(2), 1.0)
    m1, c1 = background_component(-np.eye(2), np.array([3.0, 0.0]), np.ones(2), 1.0)
    m1[2:] = [1.0, 0.0]  # the second component pushes along x1 at its centre
    gmr = GMRDynamics(np.array([0.5, 0.5]), np.stack([m0, m1]), np.stack([c0, c1]))
    result = check_attractor(gmr, attractor, 0)
    assert result.speed_at_attractor > 1e-4
    assert result.equilibrium_shift > 1e-4
    assert np.linalg.norm(gmr.velocity(np.array(result.equilibrium))) < 1e-8
