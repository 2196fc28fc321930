"""Jerk-limited online smoothing of the Cartesian target with Ruckig (community edition).

Ruckig's community edition has no position limits, so the workspace box is enforced here: the
target velocity handed to Ruckig never points at a wall faster than the arm can brake before it,
and the set-point itself is clipped into the box as the last line of defence.

A target velocity is only a feed-forward: Ruckig reaches the target position *with* that velocity
and then carries on along it, so an unchecked hint drives the arm away from a held position. Each
axis keeps a hint only towards the target and only as fast as the arm can brake within the distance
still to go; once a target is reached the velocity target drops to zero so the arm settles on it.
"""

from __future__ import annotations

import numpy as np
from ruckig import ControlInterface, InputParameter, OutputParameter, Result, Ruckig, RuckigError

from service.config import CartesianLimits, Workspace


def ruckig_step(ruckig: Ruckig, given: InputParameter, output: OutputParameter) -> Result | None:
    """One Ruckig update: its result when it produced a usable state (then passed on to the input),
    else None."""
    try:
        result = ruckig.update(given, output)
    except RuckigError:
        return None
    if result not in (Result.Working, Result.Finished):
        return None
    output.pass_to_input(given)
    return result


class CartesianSmoother:
    def __init__(self, limits: CartesianLimits, workspace: Workspace, dt: float) -> None:
        self._ruckig = Ruckig(3, dt)
        self._dt = dt
        self._input = InputParameter(3)
        self._output = OutputParameter(3)
        self._input.max_velocity = [limits.max_velocity] * 3
        self._input.max_acceleration = [limits.max_acceleration] * 3
        self._input.max_jerk = [limits.max_jerk] * 3
        self._max_velocity = limits.max_velocity
        self._max_acceleration = limits.max_acceleration
        self._limits = limits
        self._low = np.asarray(workspace.min, dtype=float)
        self._high = np.asarray(workspace.max, dtype=float)
        self.position = np.zeros(3)
        self.velocity = np.zeros(3)
        self.acceleration = np.zeros(3)
        self.stopping = False
        self.recoveries = 0

    def reset(self, position: np.ndarray) -> None:
        self.position = np.clip(np.asarray(position, dtype=float), self._low, self._high)
        self.velocity = np.zeros(3)
        self.acceleration = np.zeros(3)
        self._input.current_position = self.position.tolist()
        self._input.current_velocity = [0.0, 0.0, 0.0]
        self._input.current_acceleration = [0.0, 0.0, 0.0]
        self.hold()

    def track(self, position: np.ndarray, velocity: np.ndarray) -> None:
        """Stream a new target state; Ruckig plans towards it from the current set-point."""
        target = np.clip(position, self._low, self._high)
        self._input.control_interface = ControlInterface.Position
        self._input.target_position = target.tolist()
        feed_forward = self._bounded_by_distance(target, self._safe_target_velocity(target, velocity))
        self._input.target_velocity = feed_forward.tolist()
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
        result = ruckig_step(self._ruckig, self._input, self._output)
        if result is None:
            return self._recover()
        if result == Result.Finished and not self.stopping and any(self._input.target_velocity):
            # Reached the target with the feed-forward velocity: settle on it instead of coasting on.
            self._input.target_velocity = [0.0, 0.0, 0.0]
        position = np.array(self._output.new_position)
        clipped = np.clip(position, self._low, self._high)
        velocity = np.array(self._output.new_velocity)
        acceleration = np.array(self._output.new_acceleration)
        if not np.array_equal(clipped, position):
            # Pinned against a wall: drop the motion into it so Ruckig's state stays consistent.
            velocity[clipped != position] = 0.0
            acceleration[clipped != position] = 0.0
            self._input.current_position = clipped.tolist()
            self._input.current_velocity = velocity.tolist()
            self._input.current_acceleration = acceleration.tolist()
        self.position, self.velocity, self.acceleration = clipped, velocity, acceleration
        return clipped

    @property
    def at_rest(self) -> bool:
        return self.stopping and float(np.abs(self.velocity).max()) < 1e-6

    def _safe_target_velocity(self, target: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Limit each component so that the arm can still brake before the wall it moves towards."""
        fastest = self._limits.hint_velocity_share * self._max_velocity
        v = np.clip(np.nan_to_num(velocity), -fastest, fastest)
        deceleration = self._limits.wall_deceleration_share * self._max_acceleration
        room_up = np.sqrt(2.0 * deceleration * np.maximum(self._high - target, 0.0))
        room_down = np.sqrt(2.0 * deceleration * np.maximum(target - self._low, 0.0))
        return np.clip(v, -room_down, room_up)

    def _bounded_by_distance(self, target: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Keep a hint only towards the target, and no faster than braking at a share of the acceleration
        limit (``target_deceleration_share``) stops within the distance still to go, so it can never carry
        the arm past the target by more than that distance."""
        to_go = target - self.position
        towards = np.sign(velocity) == np.sign(to_go)
        brake = np.sqrt(2.0 * self._limits.target_deceleration_share * self._max_acceleration * np.abs(to_go))
        return np.where(towards, np.clip(velocity, -brake, brake), 0.0)

    def _recover(self) -> np.ndarray:
        """Ruckig refused the input: brake from the last good state (its velocity and acceleration
        kept, so the stop stays within the limits), with Ruckig if it accepts that, else by hand."""
        self.recoveries += 1
        self._input.current_position = self.position.tolist()
        self._input.current_velocity = self.velocity.tolist()
        self._input.current_acceleration = self.acceleration.tolist()
        self.hold()
        if ruckig_step(self._ruckig, self._input, self._output) is not None:
            self.position = np.clip(np.array(self._output.new_position), self._low, self._high)
            self.velocity = np.array(self._output.new_velocity)
            self.acceleration = np.array(self._output.new_acceleration)
        else:
            step = self._max_acceleration * self._dt
            self.velocity = self.velocity - np.clip(self.velocity, -step, step)
            self.acceleration = np.zeros(3)
            self.position = np.clip(self.position + self.velocity * self._dt, self._low, self._high)
            self._input.current_position = self.position.tolist()
            self._input.current_velocity = self.velocity.tolist()
            self._input.current_acceleration = [0.0, 0.0, 0.0]
        return self.position
