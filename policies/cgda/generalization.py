"""CGDA generalization: from a few demonstrations to one feature trajectory over n intermediate goals.

1. Normalise each demonstration in time onto [0, 1].
2. n as the original code counts it: the integer part of the mean of the demonstrations' durations,
   each rounded up to a whole second, divided by T_min (and rounded down); D_time is the plain mean.
3. Average each feature over all the demonstrations' samples that fall in each of the n equal intervals
   (the i-th average sits at the interval's centre (i + 1/2) / n).
4. Interpolate the averages with radial basis functions; the intermediate goals X_1..X_n are the
   averages themselves (the RBF passes through them) and the RBF gives the trajectory in between.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from policies.cgda.config import GeneralizationConfig
from policies.cgda.features import FeatureTrajectory, mean_duration
from policies.cgda.rbf import RbfInterpolator


def goal_count(durations: list[float] | np.ndarray, t_min: float) -> int:
    """n = floor(floor(mean(ceil(d_i))) / T_min), at least 1: each duration rounded up to whole
    seconds first, as the original generalization does (it can give one goal more than D_time / T_min)."""
    seconds = np.ceil(np.asarray(durations, dtype=float) - 1e-9)
    if seconds.size == 0:
        raise ValueError("no demonstrations")
    return max(1, int(math.floor(math.floor(float(np.mean(seconds)) + 1e-9) / t_min + 1e-12)))


def interval_averages(demonstrations: list[FeatureTrajectory], n: int) -> np.ndarray:
    """(n, m): each feature's mean over every sample of every demonstration in each time interval."""
    m = demonstrations[0].feature_count
    sums = np.zeros((n, m))
    counts = np.zeros(n)
    for demo in demonstrations:
        if demo.feature_count != m:
            raise ValueError("all demonstrations need the same features")
        bins = np.minimum((demo.normalized_times() * n).astype(int), n - 1)
        np.add.at(sums, bins, demo.values)
        counts += np.bincount(bins, minlength=n)
    if np.any(counts == 0):
        empty = [int(i) for i in np.flatnonzero(counts == 0)]
        raise ValueError(f"intervals {empty} hold no sample: lower n or give denser demonstrations")
    return sums / counts[:, None]


@dataclass(frozen=True)
class GeneralizedAction:
    """The generalized feature trajectory: its n goals and the RBF through them."""

    goals: np.ndarray
    """(n, m): X_1..X_n."""
    start: np.ndarray
    """(m,): the features before the first goal (the demonstrations' mean first frame), X_0."""
    nodes: np.ndarray
    """(n,): normalised times of the goals."""
    d_time: float
    rbf: RbfInterpolator | None = None
    end: np.ndarray | None = None
    """(m,): the demonstrations' mean last frame, where the demonstrated action ended."""

    @property
    def n(self) -> int:
        return int(len(self.goals))

    def with_start(self) -> np.ndarray:
        """(n + 1, m): X_0, X_1, ..., X_n."""
        return np.vstack([self.start, self.goals])

    def through_end(self) -> GeneralizedAction:
        """The action with the demonstrations' end appended as a last goal: X_n is an interval's average,
        so it stops short of where the demonstrations ended (a paint action's 100 %)."""
        if self.end is None:
            raise ValueError("this action was not built from demonstrations")
        return GeneralizedAction(goals=np.vstack([self.goals, self.end]), start=self.start,
                                 nodes=np.append(self.nodes, 1.0), d_time=self.d_time, end=self.end)

    def sample(self, tau: np.ndarray) -> np.ndarray:
        """The RBF trajectory at normalised times ``tau``."""
        if self.rbf is None:
            raise ValueError("this action was not built from demonstrations")
        return self.rbf(tau)


def generalize(demonstrations: list[FeatureTrajectory],
               config: GeneralizationConfig | None = None) -> GeneralizedAction:
    config = config or GeneralizationConfig()
    d_time = mean_duration(demonstrations)
    n = goal_count([d.duration for d in demonstrations], config.t_min_s)
    averages = interval_averages(demonstrations, n)
    nodes = (np.arange(n) + 0.5) / n
    rbf = RbfInterpolator(nodes, averages, config.rbf_kernel, config.rbf_epsilon)
    start = np.mean([d.values[0] for d in demonstrations], axis=0)
    end = np.mean([d.values[-1] for d in demonstrations], axis=0)
    return GeneralizedAction(goals=averages, start=start, nodes=nodes, d_time=d_time, rbf=rbf, end=end)


def linear_action(start: list[float] | np.ndarray, end: list[float] | np.ndarray, n: int, duration: float = 0.0) -> GeneralizedAction:
    """A straight feature trajectory from ``start`` to ``end`` in n equal goals (X_n = end)."""
    start = np.atleast_1d(np.asarray(start, dtype=float))
    end = np.atleast_1d(np.asarray(end, dtype=float))
    fractions = (np.arange(1, n + 1) / n)[:, None]
    return GeneralizedAction(goals=start + fractions * (end - start), start=start,
                             nodes=fractions[:, 0], d_time=duration)


def action_from_goals(start: list[float] | np.ndarray, goals: np.ndarray, duration: float = 0.0) -> GeneralizedAction:
    goals = np.asarray(goals, dtype=float)
    goals = goals.reshape(-1, 1) if goals.ndim == 1 else goals
    n = len(goals)
    return GeneralizedAction(goals=goals, start=np.atleast_1d(np.asarray(start, dtype=float)),
                             nodes=np.arange(1, n + 1) / n, d_time=duration)
