"""Dynamic time warping discrepancy between two feature trajectories (Euclidean frame distance).

``D[i, j] = d(a_i, b_j) + min(D[i-1, j-1], D[i-1, j], D[i, j-1])`` with ``D[0, 0] = d(a_0, b_0)``; the
discrepancy is ``D[-1, -1]``, the cost of the cheapest monotone alignment of the whole of both.

Each row is computed at once: with ``t_j = d_ij + min(D[i-1, j-1], D[i-1, j])`` the left dependency
``D[i, j] = min(t_j, d_ij + D[i, j-1])`` unrolls to ``D[i, j] = S_j + min_{k<=j}(t_k - S_k)`` where
``S`` is the running sum of row i's frame distances, a ``minimum.accumulate`` (exact up to rounding).
:class:`DtwRows` keeps the last row so that appending one observed frame costs one row; entry
``row[k]`` is then the discrepancy against the reference's first ``k + 1`` frames.
"""

from __future__ import annotations

import numpy as np


def _frames(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    return x.reshape(-1, 1) if x.ndim == 1 else x


def frame_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distance between every frame of ``a`` (N, m) and every frame of ``b`` (M, m)."""
    a, b = _frames(a), _frames(b)
    if a.shape[1] == 1:
        return np.abs(a - b.T)
    diff = a[:, None, :] - b[None, :, :]
    return np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))


def _next_row(previous: np.ndarray | None, distances: np.ndarray) -> np.ndarray:
    running = np.cumsum(distances)
    if previous is None:
        return running
    t = np.empty_like(distances)
    t[0] = distances[0] + previous[0]
    np.minimum(previous[:-1], previous[1:], out=t[1:])
    t[1:] += distances[1:]
    return running + np.minimum.accumulate(t - running)


def cost_matrix(distances: np.ndarray) -> np.ndarray:
    """Accumulated DTW cost ``D`` for a matrix of frame distances."""
    distances = np.asarray(distances, dtype=float)
    out = np.empty_like(distances)
    row = None
    for i in range(distances.shape[0]):
        row = _next_row(row, distances[i])
        out[i] = row
    return out


def dtw(a: np.ndarray, b: np.ndarray) -> float:
    """The DTW discrepancy between trajectories ``a`` (N, m) and ``b`` (M, m); 1-D means m = 1."""
    distances = frame_distances(a, b)
    if distances.size == 0:
        raise ValueError("DTW needs two non-empty trajectories")
    if distances.shape[0] > distances.shape[1]:  # fewer, longer rows: fewer Python iterations
        distances = distances.T
    row = _next_row(None, distances[0])
    for i in range(1, distances.shape[0]):
        row = _next_row(row, distances[i])
    return float(row[-1])


class DtwRows:
    """Incremental DTW of a growing observed trajectory against a fixed reference."""

    def __init__(self, reference: np.ndarray) -> None:
        self.reference = _frames(reference)
        self._row: np.ndarray | None = None
        self.length = 0

    def _distances(self, frame: np.ndarray) -> np.ndarray:
        frame = np.asarray(frame, dtype=float).reshape(1, -1)
        return frame_distances(frame, self.reference)[0]

    def peek(self, frame: np.ndarray) -> np.ndarray:
        """The row that appending ``frame`` would give (the state is unchanged)."""
        return _next_row(self._row, self._distances(frame))

    def append(self, frame: np.ndarray) -> np.ndarray:
        self._row = self.peek(frame)
        self.length += 1
        return self._row

    def copy(self) -> DtwRows:
        clone = DtwRows.__new__(DtwRows)
        clone.reference, clone._row, clone.length = self.reference, self._row, self.length
        return clone

    @property
    def row(self) -> np.ndarray | None:
        return self._row
