"""Consecutive blocks of a take in time, for cross-fitting a judge on the demonstrations.

A judge built from some windows of a take is never scored on those windows: each block is held out
in turn, and ``gap`` windows either side of it are left out of the rest, so that no held-out window
shares a sample with a window the judge was built from (windows overlap: their stride is shorter
than their length).
"""

from __future__ import annotations

import numpy as np


def time_folds(count: int, folds: int, gap: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(train, held_out) window indices for each of ``folds`` consecutive blocks of ``count`` windows
    cut in time order; ``gap`` windows on either side of the held-out block are in neither."""
    if folds < 2:
        raise ValueError(f"cross-fitting needs at least 2 folds, got {folds}")
    if count < folds:
        raise ValueError(f"{count} windows cannot be split into {folds} folds")
    edges = np.linspace(0, count, folds + 1).round().astype(int)
    indices = np.arange(count)
    return [(indices[(indices < start - gap) | (indices >= end + gap)], indices[start:end])
            for start, end in zip(edges[:-1], edges[1:])]
