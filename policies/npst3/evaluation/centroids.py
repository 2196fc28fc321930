"""Nearest-centroid judging, shared by the judges that compare per-window descriptors (Laban, forced
choice, geometry): each style's centroid is the median of its take windows' descriptors, and each
descriptor is divided by the within-style spread (the mean interquartile range over the styles)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

MIN_SPREAD = 1e-6  # a descriptor no style varies in still divides safely


def fit_centroids(windows_by_style: dict[str, np.ndarray], describe: Callable[[np.ndarray], np.ndarray]
                  ) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """(styles, (styles, D) median descriptors, (D,) spread) from each style's take windows."""
    empty = [s for s, w in windows_by_style.items() if len(w) == 0]
    if empty:
        raise ValueError(f"no take windows for style(s) {', '.join(empty)}")
    described = [describe(w) for w in windows_by_style.values()]
    centroids = np.stack([np.median(d, axis=0) for d in described])
    spread = np.mean([np.subtract(*np.percentile(d, [75, 25], axis=0)) for d in described], axis=0)
    return tuple(windows_by_style), centroids, np.maximum(spread, MIN_SPREAD)


def centroid_distances(descriptors: np.ndarray, centroids: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """(N, D) descriptors -> (N, styles): scaled Euclidean distance to each style's centroid."""
    return np.linalg.norm((descriptors[:, None, :] - centroids[None]) / scale, axis=2)
