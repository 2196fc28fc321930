"""The iron mode's ``state`` message: the OET fields and what the wrist and the board say."""

from __future__ import annotations

from dataclasses import dataclass

from service.oet.state import OetSnapshot


@dataclass(frozen=True)
class IronSnapshot(OetSnapshot):
    force: float  # N: the wrist force perceived (the mean over cgda.iron.sensing_s)
    peak_force: float  # N: the highest wrist force since start
    features: list[float]  # x, y, z of the sole relative to the board (m), and the scaled force
    board_top: list[float]  # the board's top centre, m
