"""A judge on the path's shape: the one judge whose descriptors no training reward reads.

The other judges compare speed profiles (DTW), speed, acceleration and jerk magnitudes (three of
Laban's four Efforts) and velocity spectra (forced choice): quantities the ``v`` and ``kinematic``
reward terms match to the takes. This judge reads two descriptors per window, both unchanged when the
window is scaled, turned or moved:

- turning: the mean angle between successive steps, in radians (0 for a straight stroke, pi for a
  back-and-forth), over the steps longer than ``min_step_mm`` (shorter ones have no direction);
- thickness: sqrt(l3 / l1) of the window's position covariance (0 for a planar path, 1 for a path
  that fills a ball).

Not independent of the reward in full: at speed v a turn of angle a per step needs an acceleration of
about v * a across the path, so a policy that matches the takes' speeds and accelerations cannot turn
more than they allow. But it can spend that acceleration along a line instead, and no reward term says
which way to turn or how far out of a plane to go. A window's cost for a style is its distance to the
style's median descriptors, each divided by the within-style spread (the mean interquartile range over
the styles): nearest centroid, as the Laban judge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from policies.npst3.evaluation.centroids import centroid_distances, fit_centroids
from policies.npst3.evaluation.parameters import GeometryJudgeParameters


def geometry_descriptors(windows: np.ndarray, parameters: GeometryJudgeParameters) -> np.ndarray:
    """(N, T, 3) positions in mm -> (N, 2) turning (rad per step) and thickness."""
    windows = np.asarray(windows, dtype=np.float64)
    if windows.ndim != 3 or windows.shape[2] != 3 or windows.shape[1] < 3:
        raise ValueError(f"windows must be (N, T >= 3, 3), got {windows.shape}")
    steps = np.diff(windows, axis=1)
    before, after = steps[:, :-1], steps[:, 1:]
    length_before, length_after = np.linalg.norm(before, axis=2), np.linalg.norm(after, axis=2)
    counted = (length_before > parameters.min_step_mm) & (length_after > parameters.min_step_mm)
    cosine = np.einsum("ntk,ntk->nt", before, after) / np.maximum(length_before * length_after, 1e-12)
    angles = np.where(counted, np.arccos(np.clip(cosine, -1.0, 1.0)), 0.0)
    turning = angles.sum(axis=1) / np.maximum(counted.sum(axis=1), 1)  # a still window does not turn
    centred = windows - windows.mean(axis=1, keepdims=True)
    covariance = np.einsum("nti,ntj->nij", centred, centred) / windows.shape[1]
    spreads = np.linalg.eigvalsh(covariance)  # ascending
    thickness = np.sqrt(np.maximum(spreads[:, 0], 0.0) / np.maximum(spreads[:, 2], parameters.min_spread_mm2))
    return np.stack([turning, thickness], axis=1)


@dataclass(frozen=True)
class GeometryJudge:
    name = "geometry"
    styles: tuple[str, ...]
    centroids: np.ndarray  # (styles, 2) medians of the descriptors
    scale: np.ndarray  # (2,) mean within-style interquartile range
    parameters: GeometryJudgeParameters

    def costs(self, windows: np.ndarray) -> np.ndarray:
        """(N, len(styles)): scaled Euclidean distance to each style's median descriptors."""
        return centroid_distances(geometry_descriptors(windows, self.parameters), self.centroids, self.scale)


def build_geometry_judge(windows_by_style: dict[str, np.ndarray],
                         parameters: GeometryJudgeParameters) -> GeometryJudge:
    styles, centroids, scale = fit_centroids(windows_by_style, lambda w: geometry_descriptors(w, parameters))
    return GeometryJudge(styles, centroids, scale, parameters)
