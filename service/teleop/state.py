"""What the teleop control loop shares with the rest of the daemon: its status codes and snapshots."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from enum import IntEnum

import numpy as np


class Status(IntEnum):
    IDLE = 0  # running, no command received yet
    TRACKING = 1  # following a fresh operator command
    STALE = 2  # watchdog: last command too old, arm brought to a stop
    NO_OPERATOR = 3  # a live operator is required and none holds a liveliness token
    FAULT = 4  # an internal error in the control loop: the arm is held until the daemon restarts
    STOPPED = 5  # the daemon is shutting down


@dataclass(frozen=True)
class Snapshot:
    """One consistent picture of the control loop, taken on the control thread."""

    sim_time: float
    wall_time: float
    joint_positions: list[float]
    joint_velocities: list[float]
    ee_position: list[float]
    operator_target: list[float]
    policy_target: list[float]
    setpoint: list[float]
    style: str
    strength: float
    mode: str
    status: Status
    command_age: float  # seconds since the last accepted command (inf before the first)
    accepted: int
    rejected: int
    last_seq: int | None
    last_latency: float | None  # command stamp (or receipt) to the tick that used it, seconds
    tick_compute_us: float  # compute time of the latest tick
    real_time_factor: float
    overruns: int
    link_frames: list = field(default_factory=list, repr=False)  # robot LinkFrames, for the recording only

    def to_message(self) -> dict:
        message = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "link_frames"}
        message["status"] = int(self.status)
        message["status_name"] = self.status.name.lower()
        if not np.isfinite(self.command_age):
            message["command_age"] = None
        return message
