import numpy as np
import pytest
from sklearn.mixture import GaussianMixture

from shared.ds.gmm import GaussianMixtureEM


def three_blobs(n=600, seed=0):
    rng = np.random.default_rng(seed)
    means = np.array([[0.0, 0.0], [6.0, 1.0], [2.0, 7.0]])
    covs = np.array(
        [[[1.0, 0.5], [0.5, 1.0]], [[0.5, 0.0], [0.0, 2.0]], [[1.5, -0.7], [-0.7, 0.8]]]
    )
    weights = np.array([0.5, 0.3, 0.2])
    labels = rng.choice(3, size=n, p=weights)
    X = np.array([rng.multivariate_normal(means[k], covs[k]) for k in labels])
    return X, means, covs, weights


def sort_by_first(means, *arrays):
    order = np.lexsort(means.T[::-1])
    return [means[order], *[a[order] for a in arrays]]


def test_em_recovers_a_known_mixture():
    X, means, covs, weights = three_blobs(3000)
    em = GaussianMixtureEM(3, random_state=0, n_init=2).fit(X)
    got_means, got_covs, got_weights = sort_by_first(em.means_, em.covariances_, em.weights_)
    true_means, true_covs, true_weights = sort_by_first(means, covs, weights)
    assert np.allclose(got_means, true_means, atol=0.15)
    assert np.allclose(got_covs, true_covs, atol=0.25)
    assert np.allclose(got_weights, true_weights, atol=0.03)
    assert em.converged_


def test_em_matches_scikit_learn_likelihood():
    X, *_ = three_blobs(2000, seed=1)
    ours = GaussianMixtureEM(3, random_state=0, n_init=3, tol=1e-6).fit(X)
    theirs = GaussianMixture(3, random_state=0, n_init=3, tol=1e-6).fit(X)
    assert ours.score(X) == pytest.approx(theirs.score(X), abs=1e-3)
    assert ours.lower_bound_ == pytest.approx(ours.score(X), abs=1e-3)


def test_fixed_mean_stays_exactly_fixed_while_covariance_and_prior_adapt():
    X, *_ = three_blobs(1500)
    fixed = np.array([[0.3, -0.2]])  # near, but not at, the first blob's centre
    em = GaussianMixtureEM(3, fixed_means=fixed, random_state=0).fit(X)
    assert np.array_equal(em.means_[-1], fixed[0])
    # The covariance is re-estimated around the fixed centre: close to blob 0's.
    assert np.allclose(em.covariances_[-1], [[1.0, 0.5], [0.5, 1.0]], atol=0.35)
    assert 0.35 < em.weights_[-1] < 0.65


@pytest.mark.parametrize(
    "X",
    [
        np.column_stack([np.linspace(0, 1, 200), 2 * np.linspace(0, 1, 200)]),  # collinear
        np.repeat(np.array([[1.0, 2.0], [3.0, 4.0]]), 100, axis=0),  # repeated samples
        np.ones((50, 3)),  # one point repeated
    ],
    ids=["collinear", "repeated", "constant"],
)
def test_degenerate_data_gives_finite_positive_definite_mixture(X):
    em = GaussianMixtureEM(4, fixed_means=X[:1], random_state=0).fit(X)
    assert np.all(np.isfinite(em.means_)) and np.all(np.isfinite(em.covariances_))
    assert np.all(np.linalg.eigvalsh(em.covariances_) > 0)
    assert np.isfinite(em.lower_bound_)


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="fixed"):
        GaussianMixtureEM(1, fixed_means=np.zeros((2, 2))).fit(np.random.rand(20, 2))
    with pytest.raises(ValueError, match="samples"):
        GaussianMixtureEM(5).fit(np.random.rand(3, 2))
