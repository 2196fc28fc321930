"""Executed motion: a waypoint of the searched joints, smoothed by Ruckig in joint space.

One executor for everyone: :class:`WaypointStepper` advances a waypoint's motion one physics step at
a time (the daemon's paint and iron modes call it every control tick), and :class:`JointMotion` runs
the same stepper to the end of a move (the benchmark), so both time the same path.

Phase synchronisation makes every rest-to-rest move a straight line in joint space, the path the mental
executions assume; the other joints hold their current targets. The move lasts the Ruckig trajectory
plus up to ``settle_s`` of servo settling.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from ruckig import InputParameter, OutputParameter, Result, Ruckig, RuckigError, Synchronization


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

    @classmethod
    def of(cls, limits, indices: list[int], settle_s: float = 0.2) -> MotionLimits:
        """The limits of the joints ``indices`` of a robot's per-joint ``limits`` (e.g. TEO's)."""
        pick = np.asarray(indices)
        return cls(np.asarray(limits.max_velocity, dtype=float)[pick],
                   np.asarray(limits.max_acceleration, dtype=float)[pick],
                   np.asarray(limits.max_jerk, dtype=float)[pick], settle_s)


@dataclass(frozen=True)
class MotionResult:
    duration_s: float
    """Simulated time the move took (trajectory plus settling)."""
    trajectory_s: float
    tool_points: np.ndarray
    """(steps, 3) the tool position after every physics step of the move."""


class WaypointStepper:
    """Moves the searched joints ``indices`` to a waypoint, one physics step per :meth:`tick`.

    Between moves it holds the last targets. A move is over once Ruckig's trajectory has finished and
    the joints have settled within ``settle_tolerance`` (or ``settle_s`` has passed). A waypoint Ruckig
    refuses is not moved to (the joints hold where they are)."""

    def __init__(self, robot: JointRobot, indices: list[int], limits: MotionLimits,
                 lower: np.ndarray | None = None, upper: np.ndarray | None = None) -> None:
        self.robot = robot
        self.indices = np.asarray(indices)
        self.limits = limits
        dof = len(self.indices)
        self._lower = np.full(dof, -np.inf) if lower is None else np.asarray(lower, dtype=float)
        self._upper = np.full(dof, np.inf) if upper is None else np.asarray(upper, dtype=float)
        self._otg = Ruckig(dof, robot.timestep)
        self._input = InputParameter(dof)
        self._output = OutputParameter(dof)
        self._input.max_velocity = limits.max_velocity.tolist()
        self._input.max_acceleration = limits.max_acceleration.tolist()
        self._input.max_jerk = limits.max_jerk.tolist()
        self._input.synchronization = Synchronization.Phase
        self._settle_steps = int(round(limits.settle_s / robot.timestep))
        self.targets = np.array(robot.joint_positions(), dtype=float)
        self.goal = self.targets[self.indices].copy()
        self.moving = False
        self.trajectory_s = 0.0
        self._trajectory_done = True
        self._settling = 0

    def hold(self, full_targets: np.ndarray) -> None:
        """Hold the whole joint vector ``full_targets`` (no move in progress)."""
        self.targets = np.array(full_targets, dtype=float)
        self.goal = self.targets[self.indices].copy()
        self.moving = False
        self.robot.command(self.targets)

    def start(self, waypoint: np.ndarray) -> None:
        dof = len(self.indices)
        self.goal = np.clip(np.asarray(waypoint, dtype=float), self._lower, self._upper)
        inp = self._input
        inp.current_position = self.targets[self.indices].tolist()
        inp.current_velocity = [0.0] * dof
        inp.current_acceleration = [0.0] * dof
        inp.target_position = self.goal.tolist()
        inp.target_velocity = [0.0] * dof
        inp.target_acceleration = [0.0] * dof
        self.moving = True
        self._trajectory_done = False
        self._settling = 0
        self.trajectory_s = 0.0

    def tick(self) -> bool:
        """Command the robot and step its physics once; True on the step that ends a move."""
        if self.moving and not self._trajectory_done:
            try:
                result = self._otg.update(self._input, self._output)
            except RuckigError:
                result = Result.Error
            if result in (Result.Working, Result.Finished):
                # A phase-synchronised rest-to-rest move is the straight line between two points of the
                # box (the goal is clipped into it), so it stays inside without clipping every step.
                self.targets[self.indices] = self._output.new_position
                if result == Result.Finished:
                    self._trajectory_done = True
                    self.trajectory_s = self._output.trajectory.duration
                else:
                    self._output.pass_to_input(self._input)
            else:  # refuse the move: hold where the joints are commanded now
                self.goal = self.targets[self.indices].copy()
                self._trajectory_done = True
        self.robot.command(self.targets)
        self.robot.step()
        if not self.moving or not self._trajectory_done:
            return False
        if self._settling >= self._settle_steps or np.max(
                np.abs(self.robot.joint_positions()[self.indices] - self.goal)) <= self.limits.settle_tolerance:
            self.moving = False
            return True
        self._settling += 1
        return False


class JointMotion:
    """A whole move at once, through the daemon's :class:`WaypointStepper`."""

    def __init__(self, robot: JointRobot, search_indices: list[int], limits: MotionLimits,
                 lower: np.ndarray | None = None, upper: np.ndarray | None = None) -> None:
        self.robot = robot
        self.indices = np.asarray(search_indices)
        self.limits = limits
        self.stepper = WaypointStepper(robot, search_indices, limits, lower, upper)

    def hold(self, full_targets: np.ndarray) -> None:
        self.stepper.hold(full_targets)

    def move(self, waypoint: np.ndarray, on_step: Callable[[], None] | None = None) -> MotionResult:
        stepper, robot = self.stepper, self.robot
        stepper.start(waypoint)
        points = []
        while True:
            done = stepper.tick()
            points.append(robot.tool_position())
            if on_step is not None:
                on_step()
            if done:
                break
        return MotionResult(duration_s=len(points) * robot.timestep, trajectory_s=stepper.trajectory_s,
                            tool_points=np.array(points))
