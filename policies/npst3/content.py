"""The original code's content process for training episodes (preset ``content_process='thesis'``).

Each axis moves at its own constant velocity, uniform in ±content_axis_step_mm per step; at every
step, with probability content_turn_probability, all three are drawn anew. (The project's default,
``'walk'``, is :func:`policies.npst3.environment.content_walk`: a direction and a speed, with pauses.)
"""

from __future__ import annotations

import numpy as np

from policies.npst3.presets import Preset


def thesis_content(rng: np.random.Generator, preset: Preset, steps: int | None = None) -> np.ndarray:
    """A (steps or window_steps, 3) trajectory from the origin, in mm."""
    bound = preset.content_axis_step_mm
    points = np.zeros((steps or preset.window_steps, 3))
    velocity = rng.uniform(-bound, bound, 3)
    for t in range(1, len(points)):
        if rng.random() < preset.content_turn_probability:
            velocity = rng.uniform(-bound, bound, 3)
        points[t] = points[t - 1] + velocity
    return points
