"""EM for a full-covariance Gaussian mixture whose chosen components keep a fixed mean.

scikit-learn's GaussianMixture cannot hold a mean still, and the paper's Table III needs
exactly that: the attractor component stays centred on (xi*, 0) while its covariance and
prior are re-estimated. Everything else follows the textbook algorithm: k-means start,
log-domain E-step, covariance regularisation, stop on log-likelihood change, restarts.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.special import logsumexp
from sklearn.cluster import KMeans
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils import check_random_state
from threadpoolctl import threadpool_limits

LOG_2PI = np.log(2.0 * np.pi)


class GaussianMixtureEM:
    """Full-covariance GMM fitted by EM; the last rows of `fixed_means` pin the last components.

    Parameters follow scikit-learn's GaussianMixture where they mean the same thing.
    `reg_covar` is relative: it is added to the diagonal in units of each feature's variance,
    so one value works for data in millimetres and in radians alike.
    """

    def __init__(
        self,
        n_components: int,
        fixed_means: np.ndarray | None = None,
        reg_covar: float = 1e-6,
        tol: float = 1e-3,
        max_iter: int = 200,
        n_init: int = 1,
        random_state: int | np.random.RandomState | None = None,
    ) -> None:
        self.n_components = n_components
        self.fixed_means = fixed_means
        self.reg_covar = reg_covar
        self.tol = tol
        self.max_iter = max_iter
        self.n_init = n_init
        self.random_state = random_state

    def fit(self, X: np.ndarray) -> GaussianMixtureEM:
        X = np.asarray(X, dtype=float)
        fixed = self._fixed_means(X.shape[1])
        if self.n_components < max(1, len(fixed)):
            raise ValueError(f"n_components={self.n_components} is below the {len(fixed)} fixed")
        if X.shape[0] < self.n_components:
            raise ValueError(f"{X.shape[0]} samples cannot support {self.n_components} components")
        # EM runs on standardised data so that reg_covar and k-means see every feature alike.
        self.center_ = X.mean(axis=0)
        spread = X.std(axis=0)
        self.scale_ = np.where(spread > 1e-12 * max(spread.max(), 1e-300), spread, 1.0)
        Xs = (X - self.center_) / self.scale_
        fixed_s = (fixed - self.center_) / self.scale_
        rng = check_random_state(self.random_state)
        best = None
        for _ in range(self.n_init):
            result = self._fit_once(Xs, fixed_s, rng.randint(np.iinfo(np.int32).max))
            if best is None or result[3] > best[3]:
                best = result
        weights, means_s, covs_s, lower_bound, n_iter, converged = best
        self.weights_ = weights
        self.means_ = means_s * self.scale_ + self.center_
        self.means_[len(weights) - len(fixed) :] = fixed  # exact, not round-tripped
        self.covariances_ = covs_s * np.outer(self.scale_, self.scale_)
        # Log-likelihood per sample in the original units (the standardisation Jacobian).
        self.lower_bound_ = lower_bound - np.log(self.scale_).sum()
        self.n_iter_ = n_iter
        self.converged_ = converged
        return self

    def score_samples(self, X: np.ndarray) -> np.ndarray:
        """Log density of each sample under the fitted mixture."""
        return logsumexp(_log_joint(X, self.weights_, self.means_, self.covariances_), axis=1)

    def score(self, X: np.ndarray) -> float:
        return float(self.score_samples(X).mean())

    def _fixed_means(self, n_features: int) -> np.ndarray:
        if self.fixed_means is None:
            return np.empty((0, n_features))
        fixed = np.atleast_2d(np.asarray(self.fixed_means, dtype=float))
        if fixed.shape[1] != n_features:
            raise ValueError(f"fixed means have {fixed.shape[1]} features, data {n_features}")
        return fixed

    def _fit_once(self, X: np.ndarray, fixed: np.ndarray, seed: int) -> tuple:
        resp = self._initial_responsibilities(X, fixed, seed)
        weights, means, covs = self._m_step(X, resp, fixed)
        lower_bound, converged, n_iter = -np.inf, False, 0
        while n_iter < self.max_iter:
            n_iter += 1
            log_joint = _log_joint(X, weights, means, covs)
            log_norm = logsumexp(log_joint, axis=1)
            resp = np.exp(log_joint - log_norm[:, None])
            weights, means, covs = self._m_step(X, resp, fixed)
            previous, lower_bound = lower_bound, float(log_norm.mean())
            if abs(lower_bound - previous) < self.tol:
                converged = True
                break
        return weights, means, covs, lower_bound, n_iter, converged

    def _initial_responsibilities(self, X: np.ndarray, fixed: np.ndarray, seed: int) -> np.ndarray:
        """Hard k-means labels, with the centres nearest the fixed means replaced by them."""
        K = self.n_components
        # One thread: on a busy machine OpenMP's spinning threads cost 50x the clustering.
        with warnings.catch_warnings(), threadpool_limits(1):
            # Repeated samples give fewer distinct clusters than K: EM copes, so stay quiet.
            warnings.simplefilter("ignore", ConvergenceWarning)
            centres = KMeans(n_clusters=K, n_init=1, random_state=seed).fit(X).cluster_centers_
        free = list(range(K))
        ordered = np.empty_like(centres)
        for j, mean in enumerate(fixed):
            nearest = min(free, key=lambda c: np.sum((centres[c] - mean) ** 2))
            free.remove(nearest)
            ordered[K - len(fixed) + j] = mean
        ordered[: K - len(fixed)] = centres[free]
        sq_dist = ((X[:, None, :] - ordered[None]) ** 2).sum(axis=2)
        resp = np.zeros((X.shape[0], K))
        resp[np.arange(X.shape[0]), sq_dist.argmin(axis=1)] = 1.0
        return resp

    def _m_step(self, X: np.ndarray, resp: np.ndarray, fixed: np.ndarray) -> tuple:
        n_samples, n_features = X.shape
        nk = resp.sum(axis=0) + 10 * np.finfo(float).eps
        means = resp.T @ X / nk[:, None]
        if len(fixed):
            means[-len(fixed) :] = fixed
        covs = np.empty((len(nk), n_features, n_features))
        for k in range(len(nk)):
            diff = X - means[k]
            covs[k] = (resp[:, k, None] * diff).T @ diff / nk[k]
            covs[k].flat[:: n_features + 1] += self.reg_covar
        return nk / n_samples, means, covs


def table_iii_em(
    options,
    n_components: int,
    fixed_means: np.ndarray,
    random_state: int,
    n_init: int | None = None,
) -> GaussianMixtureEM:
    """The EM of the Table III loop and of the choice of K, set up from FitOptions."""
    return GaussianMixtureEM(
        n_components=n_components,
        fixed_means=fixed_means,
        reg_covar=options.reg_covar,
        tol=options.tol,
        max_iter=options.max_iter,
        n_init=options.n_init if n_init is None else n_init,
        random_state=random_state,
    )


def _log_joint(X: np.ndarray, weights: np.ndarray, means: np.ndarray, covs: np.ndarray):
    """log(pi_k N(x; mu_k, Sigma_k)) for every sample and component, shape (n, K)."""
    X = np.atleast_2d(X)
    chol = np.linalg.cholesky(covs)
    # Whitening by the inverse Cholesky factor as one matrix product per component.
    whiten = np.linalg.inv(chol).swapaxes(1, 2)
    log_det = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
    out = np.empty((X.shape[0], len(weights)))
    for k in range(len(weights)):
        z = X @ whiten[k] - means[k] @ whiten[k]
        out[:, k] = (z * z).sum(axis=1)
    return np.log(weights) - 0.5 * (X.shape[1] * LOG_2PI + log_det + out)
