"""What an OET mode (paint, iron) shares with the rest of the daemon: its status codes and snapshots.

The codes are published as ``status`` (and ``status_name``, the lower-case name) in the ``state``
message and in ``status`` events; PROTOCOL.md pairs each with its meaning. FAULT and STOPPED have the
same codes as teleop's (:class:`service.teleop.state.Status`), so a client can tell a fault the same
way in every mode.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from enum import IntEnum


class Status(IntEnum):
    PLANNING = 0  # the planner is evolving the next waypoint; the arm holds the last one
    MOVING = 1  # the arm executes a waypoint: a rest-to-rest Ruckig move in joint space
    DONE = 2  # the action is over; the arm holds until something starts it again
    FAULT = 4  # the planner or another daemon thread failed: the arm ends its move and holds, the daemon exits 1
    STOPPED = 5  # the daemon is shutting down

    @property
    def label(self) -> str:
        return self.name.lower()


@dataclass(frozen=True)
class OetSnapshot:
    """One picture of an OET mode, the ``state`` message's fields (taken on the I/O thread)."""

    sim_time: float
    wall_time: float
    mode: str
    status: Status
    joint_positions: list[float]
    tool_position: list[float]
    goal_index: int  # the last intermediate goal OET localized (0: the start, goals: the final goal)
    goals: int
    evaluations: int  # mental executions so far
    waypoints: int
    last_rit_s: float  # last_planning_s + last_motion_s
    last_planning_s: float
    last_motion_s: float
    real_time_factor: float
    overruns: int

    def to_message(self) -> dict:
        message = asdict(self)
        message["status"] = int(self.status)
        message["status_name"] = self.status.label
        return message
