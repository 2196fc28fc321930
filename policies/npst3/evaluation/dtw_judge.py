"""A judge on the raw motion: nearest-neighbour matching of speed profiles under time warping.

A window (50 samples at 10 Hz) becomes its speed profile, the 49 distances between consecutive
samples: invariant to where the motion is and how it is turned, so the operator's choice of path
does not enter, while every rise, pause and burst of the hand stays in, in order. Two profiles are
compared by dynamic time warping within a Sakoe-Chiba band (a burst half a second early still
matches), summing absolute speed differences along the cheapest alignment. A style's cost for a
window is the mean distance to its ``neighbours`` nearest windows of that style's take.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from policies.npst3.evaluation.parameters import DtwJudgeParameters

_CHUNK = 64  # windows scored at once: bounds the (chunk, references) arrays of the recursion


def speed_profiles(windows: np.ndarray) -> np.ndarray:
    """(N, T, 3) positions -> (N, T - 1) speeds (mm per sample)."""
    windows = np.asarray(windows, dtype=np.float64)
    if windows.ndim != 3 or windows.shape[2] != 3 or windows.shape[1] < 2:
        raise ValueError(f"windows must be (N, T >= 2, 3), got {windows.shape}")
    return np.linalg.norm(np.diff(windows, axis=1), axis=2)


def banded_dtw(queries: np.ndarray, references: np.ndarray, band: int) -> np.ndarray:
    """DTW distance between every 1-D query (N, L) and reference (M, L) of equal length: (N, M).

    D[i, j] = |q_i - r_j| + min(D[i-1, j-1], D[i-1, j], D[i, j-1]), only for |i - j| <= band."""
    queries, references = np.asarray(queries, dtype=np.float64), np.asarray(references, dtype=np.float64)
    if queries.ndim != 2 or references.ndim != 2 or queries.shape[1] != references.shape[1]:
        raise ValueError(f"need (N, L) and (M, L) sequences, got {queries.shape} and {references.shape}")
    length = queries.shape[1]
    q, r = queries[:, None, :], references[None, :, :]
    previous: dict[int, np.ndarray] = {}
    for i in range(length):
        row: dict[int, np.ndarray] = {}
        for j in range(max(0, i - band), min(length, i + band + 1)):
            cost = np.abs(q[:, :, i] - r[:, :, j])
            if i == 0 and j == 0:
                row[j] = cost
                continue
            steps = [d for d in (previous.get(j - 1), previous.get(j), row.get(j - 1)) if d is not None]
            row[j] = cost + np.minimum.reduce(steps) if len(steps) > 1 else cost + steps[0]
        previous = row
    return previous[length - 1]


@dataclass(frozen=True)
class DtwJudge:
    name = "dtw"
    styles: tuple[str, ...]
    references: tuple[np.ndarray, ...]  # per style, (M_s, L) speed profiles of the take's windows
    parameters: DtwJudgeParameters

    def costs(self, windows: np.ndarray) -> np.ndarray:
        """(N, len(styles)): mean DTW distance to each style's nearest take windows (lower: more alike)."""
        profiles = speed_profiles(windows)
        out = np.zeros((len(profiles), len(self.styles)))
        for start in range(0, len(profiles), _CHUNK):
            chunk = profiles[start:start + _CHUNK]
            for s, reference in enumerate(self.references):
                distances = np.sort(banded_dtw(chunk, reference, self.parameters.band), axis=1)
                out[start:start + len(chunk), s] = distances[:, :min(self.parameters.neighbours, distances.shape[1])].mean(1)
        return out


def build_dtw_judge(windows_by_style: dict[str, np.ndarray], parameters: DtwJudgeParameters) -> DtwJudge:
    empty = [s for s, w in windows_by_style.items() if len(w) == 0]
    if empty:
        raise ValueError(f"no take windows for style(s) {', '.join(empty)}")
    return DtwJudge(tuple(windows_by_style), tuple(speed_profiles(w) for w in windows_by_style.values()), parameters)
