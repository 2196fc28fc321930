"""Constraints on candidate waypoints, enforced with a death penalty (a broken constraint gives the
candidate ``death_penalty`` as fitness, without executing it).

- Spatial: the tool stays inside the task's bounding box dilated by ``dilation`` metres on every side
  (at the waypoint, or along the whole tool path).
- Velocity: no searched joint changes by more than ``max_step`` between consecutive waypoints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from policies.cgda.config import ConstraintConfig


@dataclass(frozen=True)
class SpatialBox:
    lower: np.ndarray
    upper: np.ndarray
    whole_path: bool = False

    def allows(self, tool_points: np.ndarray) -> bool:
        points = tool_points if self.whole_path else tool_points[-1:]
        return bool(np.all(points >= self.lower) and np.all(points <= self.upper))


@dataclass(frozen=True)
class JointStep:
    max_step: float

    def allows(self, q_from: np.ndarray, q_to: np.ndarray) -> bool:
        return bool(np.max(np.abs(np.asarray(q_to) - np.asarray(q_from))) <= self.max_step)


@dataclass
class ConstraintSet:
    """The constraints of one task; joint ones are checked before any kinematics, spatial ones on the
    mental execution's tool path."""

    joint: list[JointStep] = field(default_factory=list)
    spatial: list[SpatialBox] = field(default_factory=list)
    death_penalty: float = 1e9
    rejected: int = 0

    def allows_joints(self, q_from: np.ndarray, q_to: np.ndarray) -> bool:
        if all(c.allows(q_from, q_to) for c in self.joint):
            return True
        self.rejected += 1
        return False

    def allows_path(self, tool_points: np.ndarray) -> bool:
        if all(c.allows(tool_points) for c in self.spatial):
            return True
        self.rejected += 1
        return False

    @property
    def empty(self) -> bool:
        return not self.joint and not self.spatial


def dilated_box(lower: np.ndarray, upper: np.ndarray, dilation: float) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(lower, dtype=float) - dilation, np.asarray(upper, dtype=float) + dilation


def build_constraints(config: ConstraintConfig, task_bounds: tuple[np.ndarray, np.ndarray]) -> ConstraintSet:
    joint = [JointStep(math.radians(config.velocity.max_step_deg))] if config.velocity.enabled else []
    spatial = []
    if config.spatial.enabled:
        lower, upper = dilated_box(*task_bounds, config.spatial.dilation)
        spatial.append(SpatialBox(lower, upper, whole_path=config.spatial.check == "path"))
    return ConstraintSet(joint, spatial, config.death_penalty)
