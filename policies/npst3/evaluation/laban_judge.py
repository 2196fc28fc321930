"""A judge on Laban's Effort qualities, computed per window as usually defined for one end effector
(e.g. Larboulette & Gibet 2015, "A review of computable expressive descriptors of human motion"):

- Weight (strong / light): the largest kinetic energy over the window, max_t |v_t|^2 (unit mass);
- Time (sudden / sustained): the mean magnitude of the acceleration, mean_t |a_t|;
- Space (indirect / direct): the path's directness, net displacement over distance travelled;
- Flow (bound / free): the mean magnitude of the jerk, mean_t |j_t|.

Weight, Time and Flow are compared in logarithms (they span orders of magnitude), Space as it is.
A window's cost for a style is its distance to the style's median descriptors, each descriptor
divided by its within-style spread (the mean interquartile range over the styles): nearest centroid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from policies.npst3.evaluation.centroids import centroid_distances, fit_centroids
from policies.npst3.evaluation.parameters import LabanJudgeParameters

EFFORTS = ("weight", "time", "space", "flow")


def effort_descriptors(windows: np.ndarray, parameters: LabanJudgeParameters) -> np.ndarray:
    """(N, T, 3) positions in mm at a fixed rate -> (N, 4) Weight, Time, Space, Flow (per-sample units)."""
    windows = np.asarray(windows, dtype=np.float64)
    if windows.ndim != 3 or windows.shape[2] != 3 or windows.shape[1] < 4:
        raise ValueError(f"windows must be (N, T >= 4, 3), got {windows.shape}")
    velocity = np.diff(windows, axis=1)
    speed = np.linalg.norm(velocity, axis=2)
    weight = np.max(speed ** 2, axis=1)
    time = np.linalg.norm(np.diff(windows, 2, axis=1), axis=2).mean(1)
    flow = np.linalg.norm(np.diff(windows, 3, axis=1), axis=2).mean(1)
    path = speed.sum(1)
    net = np.linalg.norm(windows[:, -1] - windows[:, 0], axis=1)
    space = np.where(path < parameters.min_path_mm, 1.0, net / np.maximum(path, parameters.min_path_mm))
    return np.stack([weight, time, space, flow], axis=1)


def _compared(descriptors: np.ndarray, parameters: LabanJudgeParameters) -> np.ndarray:
    out = descriptors.copy()
    for k in (0, 1, 3):
        out[:, k] = np.log(descriptors[:, k] + parameters.floor)
    return out


@dataclass(frozen=True)
class LabanJudge:
    name = "laban"
    styles: tuple[str, ...]
    centroids: np.ndarray  # (styles, 4) medians of the compared descriptors
    scale: np.ndarray  # (4,) mean within-style interquartile range
    parameters: LabanJudgeParameters

    def costs(self, windows: np.ndarray) -> np.ndarray:
        """(N, len(styles)): scaled Euclidean distance to each style's median Effort."""
        return centroid_distances(_compared(effort_descriptors(windows, self.parameters), self.parameters),
                                  self.centroids, self.scale)


def build_laban_judge(windows_by_style: dict[str, np.ndarray], parameters: LabanJudgeParameters) -> LabanJudge:
    styles, centroids, scale = fit_centroids(
        windows_by_style, lambda w: _compared(effort_descriptors(w, parameters), parameters))
    return LabanJudge(styles, centroids, scale, parameters)
