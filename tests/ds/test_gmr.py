import numpy as np
import pytest
from gmr import GMM
from scipy.stats import multivariate_normal

from shared.ds.gmm import GaussianMixtureEM
from shared.ds.gmr import GMRDynamics


@pytest.fixture(scope="module", params=[2, 3])
def mixture(request):
    d = request.param
    rng = np.random.default_rng(d)
    X = rng.normal(size=(1500, 2 * d)) @ rng.normal(size=(2 * d, 2 * d))
    X[:500] += 3.0
    em = GaussianMixtureEM(5, random_state=0).fit(X)
    return em, GMRDynamics(em.weights_, em.means_, em.covariances_), X[:40, :d]


def textbook(em, x):
    """E[v | x] by the conditioning formula, one point at a time."""
    d = len(x)
    weights, local = [], []
    for pi, mu, S in zip(em.weights_, em.means_, em.covariances_, strict=True):
        weights.append(pi * multivariate_normal(mu[:d], S[:d, :d]).pdf(x))
        local.append(mu[d:] + S[d:, :d] @ np.linalg.solve(S[:d, :d], x - mu[:d]))
    weights = np.array(weights) / np.sum(weights)
    return weights @ np.array(local)


def test_matches_the_textbook_conditioning_formula(mixture):
    em, gmr, X = mixture
    expected = np.array([textbook(em, x) for x in X])
    assert np.allclose(gmr.velocity(X), expected, rtol=1e-9, atol=1e-9)


def test_matches_the_gmr_package(mixture):
    em, gmr, X = mixture
    d = X.shape[1]
    reference = GMM(len(em.weights_), em.weights_, em.means_, em.covariances_)
    assert np.allclose(gmr.velocity(X), reference.predict(np.arange(d), X), atol=1e-9)


def test_one_point_equals_the_batch(mixture):
    _, gmr, X = mixture
    assert np.allclose(gmr.velocity(X[3]), gmr.velocity(X)[3], rtol=1e-12, atol=1e-12)
    assert gmr.velocity(X[3]).shape == (X.shape[1],)


def test_analytic_jacobian_matches_finite_differences(mixture):
    _, gmr, X = mixture
    d, eps = X.shape[1], 1e-6
    numeric = np.stack(
        [(gmr.velocity(X + eps * e) - gmr.velocity(X - eps * e)) / (2 * eps) for e in np.eye(d)],
        axis=2,
    )
    assert np.allclose(gmr.jacobian(X), numeric, rtol=1e-5, atol=1e-6)
    assert np.allclose(gmr.jacobian(X[0]), gmr.jacobian(X)[0])


def test_regression_matrices_are_eq_9(mixture):
    em, gmr, X = mixture
    d = X.shape[1]
    k = 2
    S = em.covariances_[k]
    A = S[d:, :d] @ np.linalg.inv(S[:d, :d])
    assert np.allclose(gmr.A[k], A)
    assert np.allclose(gmr.B[k], em.means_[k, d:] - A @ em.means_[k, :d])
    h = gmr.responsibilities(X)
    assert np.allclose(h.sum(axis=1), 1.0)
    f = np.einsum("nk,nkd->nd", h, np.einsum("kij,nj->nki", gmr.A, X) + gmr.B[None])
    assert np.allclose(gmr.velocity(X), f)


def test_confidence_map_is_log_of_largest_unnormalised_density(mixture):
    em, gmr, X = mixture
    d = X.shape[1]
    far = X + 1e3
    expected = [
        max(
            np.log(pi) + multivariate_normal(mu[:d], S[:d, :d]).logpdf(x)
            for pi, mu, S in zip(em.weights_, em.means_, em.covariances_, strict=True)
        )
        for x in np.vstack([X[:5], far[:5]])
    ]
    assert np.allclose(gmr.log_max_density(np.vstack([X[:5], far[:5]])), expected)
    # Unlike log max_k h_k, it does fall below -10 far from the data.
    assert np.all(gmr.log_max_density(far) < -10)
