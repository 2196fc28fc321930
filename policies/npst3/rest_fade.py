"""The style fades out while the operator holds still, and back in when the operator moves.

A style policy trained on a person's moving takes keeps moving when its content stops: without this the
shipped styles move the robot at 5 to 18 mm per 0.1 s around an operator who holds still (README). Here the
styled target's offset from the operator is multiplied by a factor ``m`` in [0, 1]:

    speed = the operator's mean speed over the last ``window_s``
    goal  = 0 at speed <= still_mm_s, 1 at speed >= moving_mm_s, linear between
    m     = goal, approached by at most dt / fade_s per step (no jump, whatever the operator does)

``m`` starts at 1 (at a reset: a new style, or a fresh window), so a moving operator sees the policy exactly
as without the fade, and a still one sees the style for up to ``window_s + fade_s`` before it is gone. Only
the output is faded: the policy's own windows and offset run on, so the style returns where it would have been.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from policies.config_fields import bounded


@dataclass
class RestFadeConfig:
    """When the operator counts as still, and how fast the style fades (``policy.rest`` in the daemon's config)."""

    enabled: bool = False
    """Off by default: the rule for turning it on failed (README, "At rest the style can fade out")."""
    still_mm_s: float = bounded(2.0, min=0.0, max=1e4)
    """At or below this mean operator speed the style fades out completely."""
    moving_mm_s: float = bounded(10.0, min=0.0, max=1e4)
    """At or above this mean operator speed the style is whole (the evaluations' slowest operator moves 10 mm/s)."""
    window_s: float = bounded(0.5, min=0.0, max=60.0)
    """The operator's speed is its mean over this long (0: the last step alone)."""
    fade_s: float = bounded(1.0, min=0.0, max=60.0)
    """The fade from whole to none (or back) takes at least this long (0: at once)."""

    def problem(self) -> str | None:
        """What no single field can check, or None."""
        if self.moving_mm_s <= self.still_mm_s:
            return f"moving_mm_s ({self.moving_mm_s}) must be above still_mm_s ({self.still_mm_s})"
        return None


class RestFade:
    """The factor ``m``, one step at a time at the policy's rate."""

    def __init__(self, config: RestFadeConfig, rate_hz: float) -> None:
        if rate_hz <= 0 or config.problem():
            raise ValueError(f"a rest fade needs a positive rate (got {rate_hz}) and "
                             f"{config.problem() or 'a valid config'}")
        self.config = config
        self.dt = 1.0 / rate_hz
        self._steps: deque[float] = deque(maxlen=max(1, round(config.window_s * rate_hz)))
        self._previous: np.ndarray | None = None
        self.factor = 1.0

    def reset(self, operator_mm: np.ndarray) -> None:
        self._steps.clear()
        self._previous = np.asarray(operator_mm, dtype=np.float64).copy()
        self.factor = 1.0

    def step(self, operator_mm: np.ndarray) -> float:
        """``m`` after the operator's new target (mm)."""
        if not self.config.enabled:
            return self.factor
        operator_mm = np.asarray(operator_mm, dtype=np.float64)
        if self._previous is not None:
            self._steps.append(float(np.linalg.norm(operator_mm - self._previous)) / self.dt)
        self._previous = operator_mm.copy()
        if not self._steps:
            return self.factor
        speed = sum(self._steps) / len(self._steps)
        still, moving = self.config.still_mm_s, self.config.moving_mm_s
        goal = min(1.0, max(0.0, (speed - still) / (moving - still)))
        largest = self.dt / self.config.fade_s if self.config.fade_s > 0 else 1.0
        self.factor += min(largest, max(-largest, goal - self.factor))
        return self.factor

    def apply(self, operator_mm: np.ndarray, styled_mm: np.ndarray) -> np.ndarray:
        """The styled target with its offset from the operator scaled by the current ``m``."""
        return operator_mm + self.factor * (styled_mm - operator_mm)
