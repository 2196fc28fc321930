"""A style policy (or a control) driven online through one of three paths to the robot:

- ``ideal``: the robot reaches each 10 Hz target exactly in 0.1 s (fast; for selection);
- ``smoother``: the daemon's Cartesian Ruckig smoother follows the targets, and the set-point is
  taken as reached (about a tenth of the cost of ``daemon``);
- ``daemon``: the daemon's own path: Ruckig, the differential IK and the simulated Panda in MuJoCo
  at the physics rate; the executed end effector is what the policy sees and what is measured.

The policy side is the daemon's too: ``OnlineStyleTransfer.reset`` on the first operator sample,
then one ``step(operator, robot)`` per 0.1 s, the result blended with the operator's target by
``strength`` and handed to the smoother with the velocity of its change, as the policy stage does.
Service classes are used as they are, without Zenoh or threads. Positions are in mm from the
robot's start; the operator's shape starts there.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from policies.npst3.online import blend

MODES = ("ideal", "smoother", "daemon")
RATE_HZ = 10.0


class Stepper(Protocol):
    def reset(self, operator_m: np.ndarray, robot_m: np.ndarray) -> None: ...

    def step(self, operator_m: np.ndarray, robot_m: np.ndarray) -> np.ndarray: ...


@dataclass
class Rollout:
    operator_mm: np.ndarray  # (T, 3) the operator's targets
    targets_mm: np.ndarray  # (T, 3) the styled (blended) targets; index 0: the start
    executed_mm: np.ndarray  # (T, 3) the end effector 0.1 s after each target was given
    window_starts: np.ndarray  # (T,) bool: the policy opened a new window at this step
    window_steps_in: np.ndarray  # (T,) samples of the current window before this step's target (0: none known)
    step_seconds: np.ndarray  # (T - 1,) wall time of each policy step
    mode: str


class _Robot:
    """The part of the daemon's path after the policy stage, at the physics rate."""

    def __init__(self, mode: str) -> None:
        from service.config import DaemonConfig  # noqa: PLC0415 - only the smoother and daemon modes need the service
        from service.teleop.smoother import CartesianSmoother  # noqa: PLC0415

        config = DaemonConfig()
        self.mode = mode
        dt = 1.0 / config.control.physics_rate_hz
        self.ticks = max(1, round(config.control.physics_rate_hz / RATE_HZ))
        self.smoother = CartesianSmoother(config.robot.cartesian, config.robot.workspace, dt)
        home = np.asarray(config.robot.home, dtype=float)
        if mode == "daemon":
            from service.robots.ik import DifferentialIK  # noqa: PLC0415
            from service.robots.panda import MujocoPanda  # noqa: PLC0415

            self.robot = MujocoPanda(config.robot, dt)
            self.ik = DifferentialIK(self.robot.model, self.robot.tcp_site_id, config.robot.joints, config.robot.ik,
                                     dt, config.robot.home)
            self.robot.reset(home)
            self.ik.reset(home)
            self.start_m = self.robot.tool_position()
        else:
            from service.robots.panda import MujocoPanda  # noqa: PLC0415 - the start is the daemon's home

            self.start_m = MujocoPanda(config.robot, dt).tool_position()
        self.smoother.reset(self.start_m)

    def follow(self, target_m: np.ndarray, velocity_m_s: np.ndarray) -> np.ndarray:
        """Track (target, velocity) for 0.1 s; the tool position at its end (m)."""
        self.smoother.track(target_m, velocity_m_s)
        for _ in range(self.ticks):
            setpoint = self.smoother.step()
            if self.mode == "daemon":
                self.robot.command(self.ik.step(setpoint), self.ik.dq)
                self.robot.step()
        return self.robot.tool_position() if self.mode == "daemon" else self.smoother.position.copy()


def _window_state(stepper: object) -> tuple[int | None, int]:
    started = getattr(stepper, "windows_started", None)
    generated = getattr(stepper, "window_generated", None)
    return started, (len(generated) - 1 if generated is not None else 0)


def roll_out(stepper: Stepper, operator_mm: np.ndarray, mode: str = "ideal", strength: float = 1.0) -> Rollout:
    """Drive ``stepper`` along ``operator_mm`` ((T, 3) mm from the start) through ``mode``."""
    if mode not in MODES:
        raise ValueError(f"unknown rollout mode {mode!r} (use one of {', '.join(MODES)})")
    operator_mm = np.asarray(operator_mm, dtype=np.float64)
    if operator_mm.ndim != 2 or operator_mm.shape[1] != 3 or len(operator_mm) < 2:
        raise ValueError(f"the operator trajectory must be (T >= 2, 3), got {operator_mm.shape}")
    robot = _Robot(mode) if mode != "ideal" else None
    origin_m = robot.start_m if robot is not None else np.zeros(3)
    absolute = lambda mm: origin_m + mm / 1000.0  # noqa: E731
    count = len(operator_mm)
    targets, executed = np.zeros((count, 3)), np.zeros((count, 3))
    starts, steps_in, seconds = np.zeros(count, dtype=bool), np.zeros(count, dtype=int), np.zeros(count - 1)
    stepper.reset(absolute(operator_mm[0]), absolute(np.zeros(3)))
    before, _ = _window_state(stepper)
    measured_m = absolute(np.zeros(3))
    for t in range(1, count):
        operator_m = absolute(operator_mm[t])
        started = time.perf_counter()
        styled_m = stepper.step(operator_m, measured_m)
        seconds[t - 1] = time.perf_counter() - started
        target_m = blend(operator_m, styled_m, strength)
        after, steps_in[t] = _window_state(stepper)
        starts[t] = after is not None and before is not None and after > before
        before = after
        if robot is None:
            measured_m = target_m
        else:
            velocity = (target_m - absolute(targets[t - 1])) * RATE_HZ
            measured_m = robot.follow(target_m, velocity)
        targets[t] = (target_m - origin_m) * 1000.0
        executed[t] = (measured_m - origin_m) * 1000.0
    return Rollout(operator_mm, targets, executed, starts, steps_in, seconds, mode)
