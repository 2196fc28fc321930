"""Seeded synthetic hand motion, so the loss network and the policies train without motion capture.

- :func:`human_motion_corpus`: a mixture of human-like movements (minimum-jerk reaches, arcs, loops,
  pauses; smooth or nervous), cut into relative windows, for the autoencoder.
- :func:`procedural_style`: a continuous 10 Hz trajectory in the manner of one of the four styles
  (angry, happy, calm, sad), used as the style demonstration when no recorded take is given.

Everything is in millimetres at 10 Hz; every function takes a seed and is deterministic.
"""

from __future__ import annotations

import numpy as np

from policies.npst3.trajectories import cut_windows, scale_each_to_threshold

STYLES = ("angry", "happy", "calm", "sad")
RATE_HZ = 10.0


def minimum_jerk(start: np.ndarray, end: np.ndarray, steps: int) -> np.ndarray:
    """``steps`` samples of the minimum-jerk path from ``start`` (excluded) to ``end`` (included)."""
    s = np.arange(1, steps + 1) / steps
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    return start + (end - start) * blend[:, None]


def _random_direction(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _plane(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    u = _random_direction(rng)
    w = np.cross(u, _random_direction(rng))
    return u, w / np.linalg.norm(w)


def _arc(rng: np.random.Generator, start: np.ndarray, radius: float, turns: float, steps: int) -> np.ndarray:
    """An arc (or loop when ``turns`` >= 1) in a random plane, starting at ``start``, minimum-jerk timed."""
    u, w = _plane(rng)
    s = np.arange(1, steps + 1) / steps
    phase = 2 * np.pi * turns * (10 * s**3 - 15 * s**4 + 6 * s**5)
    centre = start - radius * u
    return centre + radius * (np.cos(phase)[:, None] * u + np.sin(phase)[:, None] * w)


def _primitive(rng: np.random.Generator, start: np.ndarray, nervous: bool) -> np.ndarray:
    kind = rng.choice(["reach", "arc", "loop", "pause"], p=[0.4, 0.25, 0.15, 0.2])
    steps = int(rng.integers(5, 25))
    if kind == "reach":
        path = minimum_jerk(start, start + _random_direction(rng) * rng.uniform(30, 250), steps)
    elif kind == "arc":
        path = _arc(rng, start, rng.uniform(30, 150), rng.uniform(0.15, 0.6), steps)
    elif kind == "loop":
        path = _arc(rng, start, rng.uniform(20, 80), 1.0, max(steps, 10))
    else:
        path = np.repeat(start[None], steps, axis=0)
    if nervous:
        path = path + rng.normal(scale=rng.uniform(0.5, 3.0), size=path.shape)
    return path


def human_motion(rng: np.random.Generator, samples: int, nervous: bool = False) -> np.ndarray:
    """A continuous (samples, 3) trajectory made of random movement primitives."""
    points = [np.zeros((1, 3))]
    count = 1
    while count < samples:
        piece = _primitive(rng, points[-1][-1], nervous)
        points.append(piece)
        count += len(piece)
    return np.concatenate(points)[:samples]


def human_motion_corpus(count: int, seed: int, length: int = 50, robot_threshold_mm: float = 300.0) -> np.ndarray:
    """``count`` relative windows (count, length, 3) of human-like motion, each scaled within RT."""
    rng = np.random.default_rng(seed)
    windows: list[np.ndarray] = []
    while sum(len(w) for w in windows) < count:
        trajectory = human_motion(rng, length * 8, nervous=bool(rng.random() < 0.3))
        windows.append(cut_windows(trajectory, length, stride=int(rng.integers(length // 5, length))))
    return scale_each_to_threshold(np.concatenate(windows)[:count], robot_threshold_mm)


# ----------------------------------------------------------------------------- the four styles
def _angry(rng: np.random.Generator, samples: int) -> np.ndarray:
    """Fast, abrupt strikes with sharp reversals and a shaking hand."""
    points = [np.zeros((1, 3))]
    while sum(len(p) for p in points) < samples:
        start = points[-1][-1]
        end = start + _random_direction(rng) * rng.uniform(60, 150)
        points.append(minimum_jerk(start, end, int(rng.integers(4, 8))))
        points.append(minimum_jerk(end, start + rng.normal(scale=20, size=3), int(rng.integers(4, 7))))
    path = np.concatenate(points)[:samples]
    return path + rng.normal(scale=3.0, size=path.shape)


def _happy(rng: np.random.Generator, samples: int) -> np.ndarray:
    """Lively sweeps with an up-and-down bounce."""
    t = np.arange(samples) / RATE_HZ
    sway = 70 * np.sin(2 * np.pi * rng.uniform(0.25, 0.4) * t + rng.uniform(0, 2 * np.pi))
    depth = 50 * np.sin(2 * np.pi * rng.uniform(0.15, 0.3) * t + rng.uniform(0, 2 * np.pi))
    bounce = 35 * np.abs(np.sin(2 * np.pi * rng.uniform(0.8, 1.2) * t))
    path = np.stack([sway, depth, bounce], axis=1)
    return path - path[0]


def _calm(rng: np.random.Generator, samples: int) -> np.ndarray:
    """Slow, smooth, wide arcs."""
    points = [np.zeros((1, 3))]
    while sum(len(p) for p in points) < samples:
        points.append(_arc(rng, points[-1][-1], rng.uniform(80, 160), rng.uniform(0.2, 0.4),
                           int(rng.integers(25, 45))))
    return np.concatenate(points)[:samples]


def _sad(rng: np.random.Generator, samples: int) -> np.ndarray:
    """Slow, small, drooping movements with pauses."""
    points = [np.zeros((1, 3))]
    while sum(len(p) for p in points) < samples:
        start = points[-1][-1]
        step = _random_direction(rng) * rng.uniform(40, 110)
        step[2] = -abs(step[2]) * 0.8 if start[2] > -150 else abs(step[2])
        points.append(minimum_jerk(start, start + step, int(rng.integers(12, 25))))
        if rng.random() < 0.5:
            points.append(np.repeat(points[-1][-1:], int(rng.integers(4, 12)), axis=0))
    return np.concatenate(points)[:samples]


_STYLE_MAKERS = {"angry": _angry, "happy": _happy, "calm": _calm, "sad": _sad}


def procedural_style(style: str, seconds: float = 40.0, seed: int = 0) -> np.ndarray:
    """A (seconds * 10, 3) trajectory in mm, at 10 Hz, in the manner of ``style``."""
    if style not in _STYLE_MAKERS:
        raise ValueError(f"no procedural generator for style {style!r}; known: {', '.join(STYLES)}")
    rng = np.random.default_rng([seed, STYLES.index(style)])
    return _STYLE_MAKERS[style](rng, int(round(seconds * RATE_HZ)))
