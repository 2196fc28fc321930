"""The wax task: the tool's x, y, z follow one revolution of a circle in a vertical plane facing the robot.

The task's state is the tool position at the end of the last motion; the features are that position.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from policies.cgda.config import OptimizerConfig, WaxConfig
from policies.cgda.generalization import GeneralizedAction, action_from_goals


class WaxCircle:
    feature_count = 3

    def __init__(self, config: WaxConfig | None = None) -> None:
        self.config = config or WaxConfig()
        self.centre = np.asarray(self.config.centre, dtype=float)
        self.radius = self.config.diameter / 2

    def point(self, angle: np.ndarray | float) -> np.ndarray:
        """Points of the circle (in the plane x = centre x), angle 0 at the side nearest the mid-plane."""
        angle = np.atleast_1d(np.asarray(angle, dtype=float))
        return self.centre + self.radius * np.stack([np.zeros_like(angle), np.cos(angle), np.sin(angle)], axis=1)

    def empty(self) -> np.ndarray:
        return np.full(3, np.nan)

    def advance(self, state: np.ndarray, tool_points: np.ndarray) -> np.ndarray:
        return np.array(np.atleast_2d(tool_points)[-1], dtype=float)

    def features(self, state: np.ndarray) -> np.ndarray:
        return state

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        extent = np.array([0.0, self.radius, self.radius])
        return self.centre - extent, self.centre + extent

    def action(self) -> GeneralizedAction:
        n = self.config.goals
        angles = 2 * np.pi * np.arange(1, n + 1) / n
        return action_from_goals(self.point(0.0)[0], self.point(angles))


def wax_optimizer(optimizer: OptimizerConfig, wax: WaxConfig) -> OptimizerConfig:
    """``optimizer`` with the wax task's own stop rule (per goal) and PSO velocity clamp."""
    return replace(optimizer, stop=replace(optimizer.stop, tolerance=wax.tolerance, max_generations=wax.max_generations),
                   pso=replace(optimizer.pso, velocity_clamp=wax.pso_velocity_clamp))
