"""A scripted operator: streams a shape (or a CSV trajectory) as Cartesian targets."""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the client (and Zenoh) load only where a trajectory is streamed
    from clients.api import NpstClient

SHAPES = ("line", "circle", "figure8", "square")


@dataclass(frozen=True)
class ShapeSpec:
    center: tuple[float, float, float] = (0.5, 0.0, 0.45)
    size: float = 0.12  # half-extent of the shape, metres
    speed: float = 0.15  # approximate path speed, m/s


def _unit_shape(name: str) -> Callable[[float], np.ndarray]:
    """Closed curve in the y-z plane over phase in [0, 1), extent about [-1, 1]."""
    def line(phase: float) -> np.ndarray:
        return np.array([0.0, math.sin(2 * math.pi * phase), 0.0])

    def circle(phase: float) -> np.ndarray:
        angle = 2 * math.pi * phase
        return np.array([0.0, math.cos(angle), math.sin(angle)])

    def figure8(phase: float) -> np.ndarray:
        angle = 2 * math.pi * phase
        return np.array([0.0, math.sin(angle), 0.6 * math.sin(2 * angle)])

    def square(phase: float) -> np.ndarray:
        corners = np.array([[0, -1, -1], [0, 1, -1], [0, 1, 1], [0, -1, 1], [0, -1, -1]], dtype=float)
        side, fraction = divmod(4.0 * (phase % 1.0), 1.0)
        side = int(side)
        return corners[side] + fraction * (corners[side + 1] - corners[side])

    shapes = {"line": line, "circle": circle, "figure8": figure8, "square": square}
    if name not in shapes:
        raise ValueError(f"unknown shape {name!r}; choose from {', '.join(SHAPES)}")
    return shapes[name]


def shape_trajectory(name: str, spec: ShapeSpec) -> Callable[[float], np.ndarray]:
    """Position (m) at time t (s) following the shape at about ``spec.speed``."""
    unit = _unit_shape(name)
    phases = np.linspace(0.0, 1.0, 401)
    points = np.array([unit(p) for p in phases]) * spec.size
    length = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    period = length / max(spec.speed, 1e-6)
    center = np.asarray(spec.center)
    return lambda t: center + spec.size * unit((t / period) % 1.0)


def file_trajectory(path: Path, rate_hz: float) -> Callable[[float], np.ndarray]:
    """A CSV of ``t,x,y,z`` or ``x,y,z`` rows (header optional), replayed and looped."""
    rows = []
    with open(path, newline="") as handle:
        for row in csv.reader(handle):
            try:
                rows.append([float(v) for v in row])
            except ValueError:
                if rows:
                    raise ValueError(f"{path}: line {len(rows) + 1} is not numeric: {row}") from None
    if not rows or len({len(r) for r in rows}) != 1 or len(rows[0]) not in (3, 4):
        raise ValueError(f"{path}: expected rows of x,y,z or t,x,y,z")
    data = np.array(rows)
    times = data[:, 0] - data[0, 0] if data.shape[1] == 4 else np.arange(len(data)) / rate_hz
    positions = data[:, -3:]
    if np.any(np.diff(times) <= 0):
        raise ValueError(f"{path}: timestamps must increase")
    total = float(times[-1]) if times[-1] > 0 else 1.0

    def at(t: float) -> np.ndarray:
        t = t % total
        return np.array([np.interp(t, times, positions[:, k]) for k in range(3)])

    return at


def stream(client: NpstClient, trajectory: Callable[[float], np.ndarray], rate_hz: float, duration: float,
           on_tick: Callable[[float], None] | None = None) -> int:
    """Send ``trajectory(t)`` at ``rate_hz`` for ``duration`` seconds; returns the number of commands sent."""
    period = 1.0 / rate_hz
    start = time.monotonic()
    sent = 0
    while True:
        t = time.monotonic() - start
        if t >= duration:
            return sent
        position = trajectory(t)
        velocity = (trajectory(t + period) - position) / period
        client.send(position, velocity)
        sent += 1
        if on_tick is not None:
            on_tick(t)
        time.sleep(max(0.0, start + sent * period - time.monotonic()))
