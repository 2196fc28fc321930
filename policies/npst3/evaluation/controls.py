"""Controls judged beside the policies: motion that carries no style, in the policies' offset box.

A judge that gives a style to a control as readily as to the policy of that style is not seeing
the style. Each control is scored as if it were each style in turn (the same motion offered for
every style, in that style's policy's box):

- ``operator``: the operator's own targets, unstyled;
- ``oscillator``: the operator plus a sine per axis of random frequency (0.1-2 Hz), phase and
  amplitude (half the box to all of it);
- ``jitter``: the operator plus hand-made shake, an offset that keeps 60 % of itself each step and
  takes a random kick of a third of the box, clipped to the box.

They step as :class:`~policies.npst3.online.OnlineStyleTransfer` does (``reset`` / ``step``, metres).
"""

from __future__ import annotations

import math

import numpy as np

CONTROL_NAMES = ("operator", "oscillator", "jitter")
RATE_HZ = 10.0


def offset_box_mm(policy: object, fallback_mm: float = 17.0) -> float:
    """The widest per-axis offset a policy may keep from the operator (its limit, whatever its form);
    ``fallback_mm`` where it has none that is finite."""
    limits = getattr(policy, "offset_limits_mm", None)
    widest = max(limits) if limits else float("inf")
    return float(widest) if math.isfinite(widest) else fallback_mm


class OperatorControl:
    """The operator's target, passed through."""

    def reset(self, operator_m: np.ndarray, robot_m: np.ndarray) -> None:
        pass

    def step(self, operator_m: np.ndarray, robot_m: np.ndarray) -> np.ndarray:
        return np.asarray(operator_m, dtype=np.float64).copy()


class OscillatorControl:
    def __init__(self, box_mm: float, seed: int) -> None:
        rng = np.random.default_rng(seed)
        self.frequency_hz = rng.uniform(0.1, 2.0, 3)
        self.phase = rng.uniform(0, 2 * np.pi, 3)
        self.amplitude_mm = rng.uniform(0.5, 1.0, 3) * box_mm
        self._t = 0

    def reset(self, operator_m: np.ndarray, robot_m: np.ndarray) -> None:
        self._t = 0

    def step(self, operator_m: np.ndarray, robot_m: np.ndarray) -> np.ndarray:
        self._t += 1
        offset = self.amplitude_mm * np.sin(2 * np.pi * self.frequency_hz * self._t / RATE_HZ + self.phase)
        return np.asarray(operator_m, dtype=np.float64) + offset / 1000.0


class JitterControl:
    def __init__(self, box_mm: float, seed: int) -> None:
        self.box_mm = box_mm
        self._seed = seed
        self.reset(np.zeros(3), np.zeros(3))

    def reset(self, operator_m: np.ndarray, robot_m: np.ndarray) -> None:
        self._rng = np.random.default_rng(self._seed)
        self._offset = np.zeros(3)

    def step(self, operator_m: np.ndarray, robot_m: np.ndarray) -> np.ndarray:
        kick = self._rng.normal(0.0, self.box_mm / 3.0, 3)
        self._offset = np.clip(0.6 * self._offset + kick, -self.box_mm, self.box_mm)
        return np.asarray(operator_m, dtype=np.float64) + self._offset / 1000.0


def make_control(name: str, box_mm: float, seed: int = 0):
    if name == "operator":
        return OperatorControl()
    if name == "oscillator":
        return OscillatorControl(box_mm, seed)
    if name == "jitter":
        return JitterControl(box_mm, seed)
    raise ValueError(f"unknown control {name!r} (use one of {', '.join(CONTROL_NAMES)})")
