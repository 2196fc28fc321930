"""Jerk-limited online smoothing of the Cartesian target with Ruckig (community edition).

Ruckig's community edition has no position limits, so the workspace box is enforced here: the
target velocity handed to Ruckig never points at a wall faster than the arm can brake before it,
and the set-point itself is clipped into the box as the last line of defence.
"""

from __future__ import annotations

import numpy as np
from ruckig import ControlInterface, InputParameter, OutputParameter, Result, Ruckig, RuckigError, Synchronization

from service.config import CartesianLimits, Workspace


class CartesianSmoother:
    def __init__(self, limits: CartesianLimits, workspace: Workspace, dt: float) -> None:
        self._ruckig = Ruckig(3, dt)
        self._input = InputParameter(3)
        self._output = OutputParameter(3)
        self._input.max_velocity = [limits.max_velocity] * 3
        self._input.max_acceleration = [limits.max_acceleration] * 3
        self._input.max_jerk = [limits.max_jerk] * 3
        self._max_velocity = limits.max_velocity
        self._max_acceleration = limits.max_acceleration
        self._low = np.asarray(workspace.min, dtype=float)
        self._high = np.asarray(workspace.max, dtype=float)
        self.position = np.zeros(3)
        self.velocity = np.zeros(3)
        self.stopping = False

    def reset(self, position: np.ndarray) -> None:
        self.position = np.clip(np.asarray(position, dtype=float), self._low, self._high)
        self.velocity = np.zeros(3)
        self._input.current_position = self.position.tolist()
        self._input.current_velocity = [0.0, 0.0, 0.0]
        self._input.current_acceleration = [0.0, 0.0, 0.0]
        self.hold()

    def track(self, position: np.ndarray, velocity: np.ndarray) -> None:
        """Stream a new target state; Ruckig plans towards it from the current set-point."""
        target = np.clip(position, self._low, self._high)
        self._input.control_interface = ControlInterface.Position
        self._input.target_position = target.tolist()
        self._input.target_velocity = self._safe_target_velocity(target, velocity).tolist()
        self._input.target_acceleration = [0.0, 0.0, 0.0]
        self.stopping = False

    def hold(self) -> None:
        """Bring the set-point to a smooth, jerk-limited stop wherever that happens."""
        self._input.control_interface = ControlInterface.Velocity
        self._input.target_velocity = [0.0, 0.0, 0.0]
        self._input.target_acceleration = [0.0, 0.0, 0.0]
        self.stopping = True

    def step(self) -> np.ndarray:
        """Advance one control period and return the new set-point (always inside the workspace)."""
        try:
            result = self._ruckig.update(self._input, self._output)
        except RuckigError:
            result = Result.Error
        if result not in (Result.Working, Result.Finished):
            self._recover()
            return self.position
        self._output.pass_to_input(self._input)
        position = np.array(self._output.new_position)
        clipped = np.clip(position, self._low, self._high)
        velocity = np.array(self._output.new_velocity)
        if not np.array_equal(clipped, position):
            # Pinned against a wall: drop the motion into it so Ruckig's state stays consistent.
            velocity[clipped != position] = 0.0
            acceleration = np.array(self._output.new_acceleration)
            acceleration[clipped != position] = 0.0
            self._input.current_position = clipped.tolist()
            self._input.current_velocity = velocity.tolist()
            self._input.current_acceleration = acceleration.tolist()
        self.position, self.velocity = clipped, velocity
        return clipped

    @property
    def at_rest(self) -> bool:
        return self.stopping and float(np.abs(self.velocity).max()) < 1e-6

    def _safe_target_velocity(self, target: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Limit each component so that the arm can still brake before the wall it moves towards."""
        v = np.clip(np.nan_to_num(velocity), -0.95 * self._max_velocity, 0.95 * self._max_velocity)
        room_up = np.sqrt(2.0 * self._max_acceleration * 0.5 * np.maximum(self._high - target, 0.0))
        room_down = np.sqrt(2.0 * self._max_acceleration * 0.5 * np.maximum(target - self._low, 0.0))
        return np.clip(v, -room_down, room_up)

    def _recover(self) -> None:
        """Ruckig refused the input: restart from the last good set-point at rest and stop there."""
        self._input.current_position = self.position.tolist()
        self._input.current_velocity = [0.0, 0.0, 0.0]
        self._input.current_acceleration = [0.0, 0.0, 0.0]
        self.velocity = np.zeros(3)
        self.hold()


class JointSmoother:
    """Jerk-limited motion of a few joints to a target position (waypoint execution)."""

    def __init__(self, max_velocity, max_acceleration, max_jerk, lower, upper, dt: float) -> None:
        dof = len(max_velocity)
        self._ruckig = Ruckig(dof, dt)
        self._input = InputParameter(dof)
        self._output = OutputParameter(dof)
        self._input.max_velocity = list(max_velocity)
        self._input.max_acceleration = list(max_acceleration)
        self._input.max_jerk = list(max_jerk)
        # Phase synchronisation moves on a straight line in joint space, as the mental executions assume.
        self._input.synchronization = Synchronization.Phase
        self._lower = np.asarray(lower, dtype=float)
        self._upper = np.asarray(upper, dtype=float)
        self.position = np.zeros(dof)
        self.finished = True

    def reset(self, position: np.ndarray) -> None:
        self.position = np.clip(np.asarray(position, dtype=float), self._lower, self._upper)
        self._input.current_position = self.position.tolist()
        self._input.current_velocity = [0.0] * len(self.position)
        self._input.current_acceleration = [0.0] * len(self.position)
        self.finished = True

    def move_to(self, target: np.ndarray) -> None:
        self._input.target_position = np.clip(np.asarray(target, dtype=float), self._lower, self._upper).tolist()
        self._input.target_velocity = [0.0] * len(self.position)
        self.finished = False

    def step(self) -> np.ndarray:
        if self.finished:
            return self.position
        try:
            result = self._ruckig.update(self._input, self._output)
        except RuckigError:
            result = Result.Error
        if result not in (Result.Working, Result.Finished):
            self.reset(self.position)  # refuse the move and stay where we are
            return self.position
        self._output.pass_to_input(self._input)
        self.position = np.clip(np.array(self._output.new_position), self._lower, self._upper)
        self.finished = result == Result.Finished
        return self.position
