"""The executed world: the real robot (any :class:`~policies.cgda.motion.JointRobot`), its Ruckig
motion and the task's live state, which only the robot's real tool path (and the collaborator) change.

Perception reads the task's features, its state and the robot's measured searched joints; it never
looks at the mental executions' data.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from policies.cgda.mental import TaskModel
from policies.cgda.motion import JointMotion, MotionResult
from policies.cgda.oet import PerceivedState


@dataclass(frozen=True)
class ExecutedStep:
    motion: MotionResult
    features_before: np.ndarray
    features_after: np.ndarray
    wall_s: float
    """Wall-clock time the simulated move took to compute."""

    @property
    def changed(self) -> bool:
        return not np.allclose(self.features_before, self.features_after)


class ExecutedWorld:
    def __init__(self, motion: JointMotion, task: TaskModel) -> None:
        self.motion = motion
        self.robot = motion.robot
        self.task = task
        self.state: Any = task.empty()

    def reset_task(self) -> None:
        self.state = self.task.empty()

    def update_task(self, change: Callable[[Any], Any]) -> None:
        """Apply an outside change to the task's state (e.g. the collaborator paints cells)."""
        self.state = change(self.state)

    def features(self) -> np.ndarray:
        return np.array(self.task.features(self.state), dtype=float)

    def searched_joints(self) -> np.ndarray:
        return self.robot.joint_positions()[self.motion.indices]

    def perceive(self) -> PerceivedState:
        began = time.perf_counter()
        state = self.state.copy() if hasattr(self.state, "copy") else self.state
        return PerceivedState(features=self.features(), joints=self.searched_joints(), task=state, perceived_at=began)

    def on_step(self) -> None:
        """Called after every physics step of a move (a world with sensors reads them here)."""

    def observe(self, motion: MotionResult) -> Any:
        """The task's state after ``motion``: by default, the task advanced along the real tool path."""
        return self.task.advance(self.state, motion.tool_points)

    def execute(self, waypoint: np.ndarray) -> ExecutedStep:
        before = self.features()
        began = time.perf_counter()
        motion = self.motion.move(waypoint, on_step=self.on_step)
        wall_s = time.perf_counter() - began
        self.state = self.observe(motion)
        return ExecutedStep(motion, before, self.features(), wall_s)
