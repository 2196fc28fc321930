"""Radial basis function interpolation (exact through its nodes), without scipy.

``f(x) = sum_i w_i phi(|x - x_i|)``; the weights solve ``Phi w = y``. Kernels and the default shape
parameter (the mean spacing of the nodes) follow scipy's ``Rbf``.
"""

from __future__ import annotations

import numpy as np


def _kernel(name: str, r: np.ndarray, epsilon: float) -> np.ndarray:
    if name == "multiquadric":
        return np.sqrt((r / epsilon) ** 2 + 1.0)
    if name == "gaussian":
        return np.exp(-((r / epsilon) ** 2))
    if name == "linear":
        return r
    if name == "cubic":
        return r ** 3
    if name == "thin_plate":
        with np.errstate(divide="ignore", invalid="ignore"):
            out = r ** 2 * np.log(r)
        return np.nan_to_num(out)
    raise ValueError(f"unknown RBF kernel {name!r}")


class RbfInterpolator:
    """Interpolates values (N, m) given at 1-D nodes (N,)."""

    def __init__(self, nodes: np.ndarray, values: np.ndarray, kernel: str = "multiquadric",
                 epsilon: float = 0.0) -> None:
        self.nodes = np.asarray(nodes, dtype=float).reshape(-1)
        values = np.asarray(values, dtype=float)
        self.values = values.reshape(-1, 1) if values.ndim == 1 else values
        if len(self.nodes) != len(self.values) or len(self.nodes) == 0:
            raise ValueError("an RBF needs one value per node")
        if len(np.unique(self.nodes)) != len(self.nodes):
            raise ValueError("RBF nodes must be distinct")
        span = float(self.nodes.max() - self.nodes.min())
        self.epsilon = epsilon if epsilon > 0 else (span / len(self.nodes) if span > 0 else 1.0)
        self.kernel = kernel
        phi = _kernel(kernel, np.abs(self.nodes[:, None] - self.nodes[None, :]), self.epsilon)
        self.weights = np.linalg.solve(phi, self.values)

    def __call__(self, x: np.ndarray | float) -> np.ndarray:
        x = np.atleast_1d(np.asarray(x, dtype=float))
        phi = _kernel(self.kernel, np.abs(x[:, None] - self.nodes[None, :]), self.epsilon)
        return phi @ self.weights
