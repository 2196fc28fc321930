"""Feature trajectories: m scalar features sampled at (possibly irregular) times."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FeatureTrajectory:
    """``values[k]`` (m features) observed at ``times[k]`` (seconds, increasing)."""

    times: np.ndarray
    values: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=float).reshape(-1)
        values = np.asarray(self.values, dtype=float)
        values = values.reshape(-1, 1) if values.ndim == 1 else values
        if len(times) != len(values) or len(times) < 2:
            raise ValueError("a feature trajectory needs as many times as frames, and at least two")
        if np.any(np.diff(times) < 0):
            raise ValueError("times must not decrease")
        if times[-1] <= times[0]:
            raise ValueError("a feature trajectory must last a positive time")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    @property
    def feature_count(self) -> int:
        return int(self.values.shape[1])

    def normalized_times(self) -> np.ndarray:
        """Times mapped onto [0, 1]: the first sample at 0, the last at 1."""
        return (self.times - self.times[0]) / self.duration


def mean_duration(demonstrations: list[FeatureTrajectory]) -> float:
    """D_time: the mean duration of the demonstrations."""
    if not demonstrations:
        raise ValueError("no demonstrations")
    return float(np.mean([d.duration for d in demonstrations]))
