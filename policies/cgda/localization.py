"""OET localization: which intermediate goal the perceived features are nearest to.

``j = argmin_{k >= last} |P_t - X_k|`` over X_0 (the start) .. X_n, never going back before the last goal
reached; ties go to the latest goal (features equally near two goals have reached the later one).
``window > 0`` looks only at the next ``window`` goals.

:func:`next_target` is the goal to evolve for: the first after j that the features do not already
meet within ``tolerance`` (generalized goals can sit closer together than the features can move).
"""

from __future__ import annotations

import numpy as np


def localize(features: np.ndarray, goals_with_start: np.ndarray, last: int = 0, window: int = 0) -> int:
    goals = np.asarray(goals_with_start, dtype=float)
    goals = goals.reshape(-1, 1) if goals.ndim == 1 else goals
    last = int(np.clip(last, 0, len(goals) - 1))
    stop = len(goals) if window <= 0 else min(len(goals), last + window + 1)
    distances = np.linalg.norm(goals[last:stop] - np.asarray(features, dtype=float).reshape(1, -1), axis=1)
    nearest = np.flatnonzero(distances <= distances.min() + 1e-12)
    return last + int(nearest[-1])


def next_target(features: np.ndarray, goals_with_start: np.ndarray, localized: int, tolerance: float) -> int:
    goals = np.asarray(goals_with_start, dtype=float)
    goals = goals.reshape(-1, 1) if goals.ndim == 1 else goals
    features = np.asarray(features, dtype=float).reshape(-1)
    for k in range(localized + 1, len(goals)):
        if np.linalg.norm(goals[k] - features) > tolerance:
            return k
    return len(goals) - 1
