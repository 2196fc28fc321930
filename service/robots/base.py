"""The one interface every robot backend implements (simulated in MuJoCo today, real hardware later)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LinkGeometry:
    """A link's collision-free display shape, for the recording: a capsule between two local points."""

    name: str
    radius: float
    start: tuple[float, float, float]
    end: tuple[float, float, float]


@dataclass(frozen=True)
class LinkFrame:
    name: str
    position: np.ndarray  # (3,) in the base frame
    rotation: np.ndarray  # (3, 3) body-to-base


class RobotBackend(ABC):
    """A robot driven by joint position set-points at a fixed physics rate."""

    joint_count: int
    timestep: float

    @abstractmethod
    def reset(self, joint_positions: np.ndarray) -> None:
        """Put the robot at rest at ``joint_positions``."""

    @abstractmethod
    def command(self, joint_targets: np.ndarray, joint_velocities: np.ndarray | None = None) -> None:
        """Set the joint position set-points the actuators track from the next step on; the
        commanded joint velocities, when given, are fed forward so a moving command is not lagged."""

    @abstractmethod
    def step(self) -> None:
        """Advance the robot by one ``timestep``."""

    @abstractmethod
    def joint_positions(self) -> np.ndarray: ...

    @abstractmethod
    def joint_velocities(self) -> np.ndarray: ...

    @abstractmethod
    def tool_position(self) -> np.ndarray:
        """End-effector (tool centre point) position in the base frame."""

    @abstractmethod
    def link_frames(self) -> list[LinkFrame]: ...

    @abstractmethod
    def link_geometry(self) -> list[LinkGeometry]: ...

    def link_poses(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """The link frames as arrays (names, (N, 3) positions, (N, 3, 3) rotations): a cheap copy for
        the control thread; backends may override it with something faster than ``link_frames``."""
        frames = self.link_frames()
        return ([f.name for f in frames], np.array([f.position for f in frames]),
                np.array([f.rotation for f in frames]))
