"""The paint mode's ``state`` message: the OET fields and the wall."""

from __future__ import annotations

from dataclasses import dataclass

from service.oet.state import OetSnapshot


@dataclass(frozen=True)
class PaintSnapshot(OetSnapshot):
    wall: list[str]  # per cell, row-major from the top left: none, robot or collaborator
    painted_percentage: float
    wasted_waypoints: int  # executed waypoints that painted nothing new
