"""Gaussian Mixture Regression of velocity on position, as a sum of local linear systems.

Eq. 9 of the paper: f(x) = sum_k h_k(x) (A_k x + B_k), with A_k = S_vx S_xx^-1,
B_k = mu_v - A_k mu_x and h_k the posterior of component k given x (Table II).
Everything that does not depend on x is computed once here, so that one evaluation is a
single matrix product followed by a softmax.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import block_diag

LOG_2PI = np.log(2.0 * np.pi)


class GMRDynamics:
    """f(x) = E[x_dot | x] of a GMM over (x, x_dot), its Jacobian, and its confidence map."""

    def __init__(
        self,
        weights: np.ndarray,
        means: np.ndarray,
        covariances: np.ndarray,
        confidence_components: np.ndarray | None = None,
    ) -> None:
        weights = np.asarray(weights, dtype=float)
        means = np.asarray(means, dtype=float)
        covariances = np.asarray(covariances, dtype=float)
        K, D = means.shape
        if D % 2:
            raise ValueError(f"a GMM over (x, x_dot) has an even dimension, not {D}")
        d = D // 2
        self.n_components, self.dim = K, d
        # Components that count for the confidence map (not the broad background ones).
        self.confidence_components = (
            np.arange(K) if confidence_components is None else np.asarray(confidence_components)
        )
        mu_x, mu_v = means[:, :d], means[:, d:]
        S_xx, S_vx = covariances[:, :d, :d], covariances[:, d:, :d]
        chol = np.linalg.cholesky(S_xx)  # (K, d, d)
        chol_inv = np.linalg.inv(chol)
        # A_k = S_vx S_xx^-1, solved rather than inverted: S_xx^T = S_xx.
        self.A = np.linalg.solve(S_xx, np.swapaxes(S_vx, 1, 2)).swapaxes(1, 2)
        self.B = mu_v - np.einsum("kij,kj->ki", self.A, mu_x)
        self.chol_inv = chol_inv
        log_det = 2.0 * np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(axis=1)
        # log(pi_k) plus the normalising constant of N(x; mu_x,k, S_xx,k).
        self.log_norm = np.log(weights) - 0.5 * (d * LOG_2PI + log_det)
        # One stacked affine map gives both the whitened offsets z_k = L_k^-1 (x - mu_k)
        # and the local velocities A_k x + B_k: rows [0, K d) and [K d, 2 K d).
        self._W = np.concatenate([chol_inv.reshape(K * d, d), self.A.reshape(K * d, d)])
        self._c = np.concatenate(
            [-np.einsum("kij,kj->ki", chol_inv, mu_x).reshape(-1), self.B.reshape(-1)]
        )
        # Batches run in a (component, sample) layout: reductions over the K components
        # then run along contiguous rows, which is several times faster than along columns.
        self._repeat = np.kron(np.eye(K), np.ones((d, 1)))  # (K d, K): h_k to each of its rows
        self._sum_k = np.kron(np.ones((1, K)), np.eye(d))  # (d, K d): sums over components
        self._neg_inv_cov = block_diag(*-np.swapaxes(chol_inv, 1, 2))  # g = -L^-T z

    def velocity(self, X: np.ndarray) -> np.ndarray:
        """f(X) for X of shape (n, d) or (d,)."""
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            return self._velocity_one(X)
        Z, F, H = self._terms(X)
        return (self._sum_k @ ((self._repeat @ H) * F)).T

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        # The hot path of the 50 Hz loop: a handful of small numpy calls, no einsum.
        Kd = self.n_components * self.dim
        y = self._W @ x + self._c
        z = y[:Kd].reshape(self.n_components, self.dim)
        log_h = self.log_norm - 0.5 * (z * z).sum(axis=1)
        h = np.exp(log_h - log_h.max())
        return h @ y[Kd:].reshape(self.n_components, self.dim) / h.sum()

    def responsibilities(self, X: np.ndarray) -> np.ndarray:
        """h_k(x), shape (n, K) (or (K,) for one point)."""
        X = np.asarray(X, dtype=float)
        _, _, H = self._terms(np.atleast_2d(X))
        return H[:, 0] if X.ndim == 1 else H.T

    def jacobian(self, X: np.ndarray) -> np.ndarray:
        """df/dx: (n, d, d) for X of shape (n, d), (d, d) for one point.

        With g_k = -S_xx,k^-1 (x - mu_k), dh_k/dx = h_k (g_k - sum_j h_j g_j), so
        J = sum_k h_k A_k + sum_k h_k f_k g_k^T - f gbar^T, where f_k = A_k x + B_k.
        """
        X = np.asarray(X, dtype=float)
        Xb = np.atleast_2d(X)
        K, d = self.n_components, self.dim
        Z, F, H = self._terms(Xb)
        H_rows = self._repeat @ H
        HF = H_rows * F
        f = self._sum_k @ HF  # (d, n)
        G = self._neg_inv_cov @ Z
        g_bar = self._sum_k @ (H_rows * G)
        J = (H.T @ self.A.reshape(K, d * d)).reshape(-1, d, d)
        for i in range(d):
            for j in range(d):
                J[:, i, j] += (HF[i::d] * G[j::d]).sum(axis=0) - f[i] * g_bar[j]
        return J[0] if X.ndim == 1 else J

    def log_max_density(self, X: np.ndarray) -> np.ndarray:
        """log max_k pi_k N(x; mu_x,k, S_xx,k): the confidence map (our reading of Eq. 18).

        Eq. 18 as printed takes log max_k h_k, but h_k is normalised, so that value never
        falls below -log K and a threshold of -10 could never trigger. The unnormalised
        component density does fall off away from the data, which is what the paper's
        Fig. 11 shows.
        """
        X = np.asarray(X, dtype=float)
        Z = self._W[: self.n_components * self.dim] @ np.atleast_2d(X).T
        Z += self._c[: self.n_components * self.dim, None]
        log_density = self.log_norm[:, None] - 0.5 * (self._repeat.T @ (Z * Z))
        values = log_density[self.confidence_components].max(axis=0)
        return values[0] if X.ndim == 1 else values

    def _terms(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Whitened offsets Z (K d, n), local velocities F = A_k x + B_k (K d, n), h (K, n)."""
        Kd = self.n_components * self.dim
        Y = self._W @ X.T + self._c[:, None]
        Z, F = Y[:Kd], Y[Kd:]
        log_h = self.log_norm[:, None] - 0.5 * (self._repeat.T @ (Z * Z))
        log_h -= log_h.max(axis=0)
        H = np.exp(log_h)
        H /= H.sum(axis=0)
        return Z, F, H
