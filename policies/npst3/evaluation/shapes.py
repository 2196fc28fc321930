"""The operator trajectories of the evaluation: (steps, 3) mm at 10 Hz, starting at the origin.

- :func:`evaluation_shapes`, for reporting: the thesis' line, sine and square, a circle and two
  piecewise-constant random walks (3 to 8 mm per 0.1 s).
- :func:`validation_shapes`, for choosing between policies (seeds, snapshots): other families, at
  other speeds spanning what an operator drives at (1 to 15 mm per 0.1 s), none of them a turned or
  mirrored evaluation shape, so that a choice made on them does not flatter the reported figures.

Every shape is folded into a box of ``FOLD_HALF_WIDTH_MM`` per axis around its start (a wall
reflects it, its speed unchanged), so that all of them fit the robot's workspace; a line becomes a
stroke back and forth.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

EVAL_STEPS = 300  # 30 s: six 5 s windows per shape, 36 per style, so that one window moves a figure little
FOLD_HALF_WIDTH_MM = 180.0  # the box the shapes are folded into, around the robot's start (within the workspace)


def fold_into_box(points: np.ndarray, half_width_mm: float = FOLD_HALF_WIDTH_MM) -> np.ndarray:
    """Reflect a trajectory at the walls of the box |x| <= half_width per axis (a triangle wave of each
    coordinate): distances between consecutive samples are kept, except where a step crosses a wall."""
    period = 4.0 * half_width_mm
    phase = np.mod(np.asarray(points, dtype=np.float64) + half_width_mm, period)
    return np.where(phase < 2 * half_width_mm, phase, period - phase) - half_width_mm


def at_speed(curve: Callable[[np.ndarray], np.ndarray], speeds_mm: np.ndarray) -> np.ndarray:
    """Samples along ``curve`` (u -> (len(u), 3) mm, drawn from u = 0 on), the i-th step ``speeds_mm[i]``
    long in arc length, relative to the curve's start."""
    wanted = np.r_[0.0, np.cumsum(speeds_mm)]
    span = 2 * np.pi
    while True:
        u = np.linspace(0.0, span, max(int(span * 400), 1000))
        dense = np.asarray(curve(u), dtype=np.float64)
        arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))]
        if arc[-1] >= wanted[-1]:
            break
        span *= 2
    return np.stack([np.interp(wanted, arc, dense[:, k]) for k in range(3)], axis=1) - dense[0]


def _piecewise_walk(rng: np.random.Generator, steps: int, speed_mm: tuple[float, float], turn_probability: float,
                    pause_probability: float) -> np.ndarray:
    """A random walk of constant-velocity stretches; each step it turns with ``turn_probability``."""
    def velocity() -> np.ndarray:
        if rng.random() < pause_probability:
            return np.zeros(3)
        direction = rng.normal(size=3)
        return direction / np.linalg.norm(direction) * rng.uniform(*speed_mm)

    points, v = np.zeros((steps, 3)), velocity()
    for t in range(1, steps):
        if rng.random() < turn_probability:
            v = velocity()
        points[t] = points[t - 1] + v
    return points


def evaluation_shapes(steps: int = EVAL_STEPS, seed: int = 7) -> dict[str, np.ndarray]:
    """The held-out shapes the figures are reported on."""
    t = np.arange(steps, dtype=np.float64)
    line = np.outer(t, np.array([3.0, 1.5, 0.0]))
    sine = np.stack([2.5 * t, np.zeros_like(t), 60.0 * np.sin(2 * np.pi * t / 40.0)], axis=1)
    corners = np.array([[0, 0, 0], [150, 0, 0], [150, 150, 0], [0, 150, 0], [0, 0, 0]], dtype=np.float64)
    perimeter = np.cumsum(np.r_[0, np.linalg.norm(np.diff(corners, axis=0), axis=1)])
    along = (4.0 * t) % perimeter[-1]
    square = np.stack([np.interp(along, perimeter, corners[:, k]) for k in range(3)], axis=1)
    angle = 2 * np.pi * t / 60.0
    circle = np.stack([80 * np.cos(angle) - 80, 80 * np.sin(angle), np.zeros_like(t)], axis=1)
    rng = np.random.default_rng(seed)
    walks = {f"walk{i}": _piecewise_walk(rng, steps, (1.0, 6.0), 0.05, 0.1) for i in (1, 2)}
    shapes = {"line": line, "sine": sine, "square": square, "circle": circle, **walks}
    return {name: fold_into_box(shape) for name, shape in shapes.items()}


def validation_shapes(steps: int = EVAL_STEPS, seed: int = 23) -> dict[str, np.ndarray]:
    """Shapes for choosing between policies: other families and speeds than :func:`evaluation_shapes`."""
    rng = np.random.default_rng(seed)
    amplitudes, phases = rng.normal(0, 60, (3, 3)), rng.uniform(0, 2 * np.pi, (3, 3))
    curves: dict[str, tuple[Callable[[np.ndarray], np.ndarray], float]] = {  # the path, and its speed in mm per step
        "figure8": (lambda u: np.stack([90 * np.sin(u), 45 * np.sin(2 * u), 0 * u], axis=1), 5.0),
        "helix": (lambda u: np.stack([50 * np.cos(u) - 50, 50 * np.sin(u), 8 * u], axis=1), 10.0),
        "rose": (lambda u: np.stack([100 * np.cos(3 * u) * np.cos(u), 100 * np.cos(3 * u) * np.sin(u),
                                     30 * np.sin(u)], axis=1), 15.0),
        "spiral": (lambda u: np.stack([u * np.cos(u), 0.5 * u * np.cos(u), u * np.sin(u)], axis=1), 1.5),
        "zigzag": (lambda u: np.stack([3 * u, 40 * (2 / np.pi) * np.arcsin(np.sin(u)), 0 * u], axis=1), 2.0),
        "smooth_random": (lambda u: sum(amplitudes[i][None] * np.sin(f * u[:, None] / 20 + phases[i][None])
                                        for i, f in enumerate((0.7, 1.3, 2.9))), 7.0),
    }
    shapes = {name: at_speed(curve, np.full(steps - 1, speed)) for name, (curve, speed) in curves.items()}
    t = np.arange(steps - 1)
    moving = (t % 30) < 20  # 2 s strokes at 12 mm per step in a new direction each, then 1 s still
    directions = np.repeat(rng.normal(size=(steps // 30 + 1, 3)), 30, axis=0)[:steps - 1]
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    shapes["stop_and_go"] = np.r_[np.zeros((1, 3)), np.cumsum(12.0 * moving[:, None] * directions, axis=0)]
    ramp = np.linspace(1.0, 15.0, steps - 1)  # a stroke (back and forth, once folded) speeding up from 1 to 15 mm per step
    shapes["speeding_stroke"] = np.r_[np.zeros((1, 3)), np.cumsum(ramp)[:, None] * np.array([[0.6, 0.0, 0.8]])]
    shapes["fast_walk"] = _piecewise_walk(rng, steps, (8.0, 15.0), 0.1, 0.0)
    return {name: fold_into_box(shape) for name, shape in shapes.items()}
