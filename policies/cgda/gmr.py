"""The GMR baseline the thesis compares CGDA with (Calinon et al.): a Gaussian mixture over time and
the features, fitted by EM, then conditioned on time (Gaussian mixture regression).

Written here in numpy (about a hundred lines): scikit-learn's ``GaussianMixture`` fits by EM but has no
conditioning, so GMR would still be ours on top of a large dependency the project does not otherwise
need, and the small ``gmr`` package is one more dependency for what these few lines do.

Fitting: the components start on K equal slices of time (Calinon's initialisation, so each component
covers one phase of the motion), then EM in the log domain until the mean log-likelihood gains less
than ``tolerance``; ``regularization`` is added to every covariance's diagonal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _log_gaussian(x: np.ndarray, mean: np.ndarray, covariance: np.ndarray) -> np.ndarray:
    """log N(x; mean, covariance) for each row of x (N, d)."""
    d = len(mean)
    chol = np.linalg.cholesky(covariance)
    solved = np.linalg.solve(chol, (x - mean).T)
    return -0.5 * (np.sum(solved ** 2, axis=0) + d * np.log(2 * np.pi)) - np.sum(np.log(np.diag(chol)))


@dataclass
class GaussianMixture:
    weights: np.ndarray
    """(K,)"""
    means: np.ndarray
    """(K, d)"""
    covariances: np.ndarray
    """(K, d, d)"""
    log_likelihood: float = float("nan")
    """Mean log-likelihood of the data it was fitted to."""
    iterations: int = 0

    @classmethod
    def fit(cls, data: np.ndarray, components: int, iterations: int = 200, tolerance: float = 1e-6,
            regularization: float = 1e-6) -> GaussianMixture:
        """EM on ``data`` (N, d) whose first column is time."""
        data = np.asarray(data, dtype=float)
        n, d = data.shape
        if components < 1 or n < components * (d + 1):
            raise ValueError(f"{n} samples are too few for {components} components in {d} dimensions")
        ridge = regularization * np.eye(d)
        slices = np.array_split(np.argsort(data[:, 0], kind="stable"), components)
        means = np.array([data[s].mean(axis=0) for s in slices])
        covariances = np.array([np.cov(data[s].T) + ridge for s in slices])
        weights = np.full(components, 1.0 / components)
        previous = -np.inf
        iteration = 0
        for iteration in range(1, iterations + 1):  # noqa: B007 - the count of iterations run is returned
            log_p = np.stack([np.log(w) + _log_gaussian(data, m, c) for w, m, c in zip(weights, means, covariances)],
                             axis=1)
            total = np.logaddexp.reduce(log_p, axis=1)
            responsibility = np.exp(log_p - total[:, None])
            mass = responsibility.sum(axis=0) + 1e-12
            weights = mass / n
            means = (responsibility.T @ data) / mass[:, None]
            for k in range(components):
                centred = data - means[k]
                covariances[k] = (responsibility[:, k, None] * centred).T @ centred / mass[k] + ridge
            likelihood = float(np.mean(total))
            if likelihood - previous < tolerance:
                break
            previous = likelihood
        return cls(weights, means, covariances, likelihood, iteration)

    def regress(self, t: np.ndarray) -> np.ndarray:
        """GMR: E[features | time = t] for each t (T,), shape (T, d - 1)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        log_h = np.stack([np.log(w) + _log_gaussian(t[:, None], m[:1], c[:1, :1])
                          for w, m, c in zip(self.weights, self.means, self.covariances)], axis=1)
        h = np.exp(log_h - np.logaddexp.reduce(log_h, axis=1)[:, None])
        out = np.zeros((len(t), self.means.shape[1] - 1))
        for k, (m, c) in enumerate(zip(self.means, self.covariances)):
            gain = c[1:, 0] / c[0, 0]
            out += h[:, k, None] * (m[1:] + np.outer(t - m[0], gain))
        return out


def time_feature_data(demonstrations) -> np.ndarray:
    """(N, 1 + m): every sample of every demonstration, its time normalised onto [0, 1] first."""
    return np.vstack([np.column_stack([d.normalized_times(), d.values]) for d in demonstrations])
