"""Executed motion: a waypoint of the searched joints, smoothed by Ruckig in joint space.

Phase synchronisation makes every rest-to-rest move a straight line in joint space, the path the mental
executions assume; the other joints hold their current targets. The move lasts the Ruckig trajectory
plus up to ``settle_s`` of servo settling.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from ruckig import InputParameter, OutputParameter, Result, Ruckig, Synchronization


class JointRobot(Protocol):
    timestep: float

    def command(self, joint_targets: np.ndarray) -> None: ...

    def step(self) -> None: ...

    def joint_positions(self) -> np.ndarray: ...

    def tool_position(self) -> np.ndarray: ...


@dataclass(frozen=True)
class MotionLimits:
    max_velocity: np.ndarray
    max_acceleration: np.ndarray
    max_jerk: np.ndarray
    settle_s: float = 0.2
    settle_tolerance: float = 1e-3
    """Radians: settling ends once every searched joint is this close to its target."""


@dataclass(frozen=True)
class MotionResult:
    duration_s: float
    """Simulated time the move took (trajectory plus settling)."""
    trajectory_s: float
    tool_points: np.ndarray
    """(steps, 3) the tool position after every physics step of the move."""


class JointMotion:
    def __init__(self, robot: JointRobot, search_indices: list[int], limits: MotionLimits) -> None:
        self.robot = robot
        self.indices = np.asarray(search_indices)
        self.limits = limits
        dof = len(self.indices)
        self._otg = Ruckig(dof, robot.timestep)
        self._targets = np.array(robot.joint_positions(), dtype=float)

    def hold(self, full_targets: np.ndarray) -> None:
        self._targets = np.array(full_targets, dtype=float)
        self.robot.command(self._targets)

    def move(self, waypoint: np.ndarray, on_step: Callable[[], None] | None = None) -> MotionResult:
        dof = len(self.indices)
        inp = InputParameter(dof)
        out = OutputParameter(dof)
        inp.current_position = self._targets[self.indices].tolist()
        inp.current_velocity = [0.0] * dof
        inp.current_acceleration = [0.0] * dof
        inp.target_position = np.asarray(waypoint, dtype=float).tolist()
        inp.target_velocity = [0.0] * dof
        inp.target_acceleration = [0.0] * dof
        inp.max_velocity = self.limits.max_velocity.tolist()
        inp.max_acceleration = self.limits.max_acceleration.tolist()
        inp.max_jerk = self.limits.max_jerk.tolist()
        inp.synchronization = Synchronization.Phase
        robot, targets, indices = self.robot, self._targets, self.indices
        points = []
        steps = 0
        trajectory_s = 0.0
        while True:
            result = self._otg.update(inp, out)
            if result not in (Result.Working, Result.Finished):
                raise RuntimeError(f"Ruckig failed: {result}")
            targets[indices] = out.new_position
            robot.command(targets)
            robot.step()
            steps += 1
            points.append(robot.tool_position())
            if on_step is not None:
                on_step()
            if result == Result.Finished:
                trajectory_s = out.trajectory.duration
                break
            out.pass_to_input(inp)
        goal = np.asarray(waypoint, dtype=float)
        for _ in range(int(round(self.limits.settle_s / robot.timestep))):
            if np.max(np.abs(robot.joint_positions()[indices] - goal)) <= self.limits.settle_tolerance:
                break
            robot.step()
            steps += 1
            points.append(robot.tool_position())
            if on_step is not None:
                on_step()
        return MotionResult(duration_s=steps * robot.timestep, trajectory_s=trajectory_s, tool_points=np.array(points))
