"""One NPST3 training episode: follow a content walk, revealed one step ahead, in a given style.

Content C is a random constant-velocity walk that changes direction (or pauses) now and then; the
style window S is one demonstration window. The generated trajectory G starts at the origin; each
of the 49 steps adds one point G[t+1] = G[t] + action, while C is known up to C[t+1] (as in
teleoperation, the operator's target is known one step before the robot must reach it). The reward
of a step is the NPST3 reward of the trajectories so far; the last step adds the endpoint loss.
"""

from __future__ import annotations

import numpy as np
import torch

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.content import thesis_content
from policies.npst3.losses import LOSS_NAMES, LossForm, kinematic_target, reward, step_losses
from policies.npst3.presets import Preset, offset_limits
from policies.npst3.trajectories import pad


ACTION_MODES = ("velocity", "content_offset", "content_velocity")
ENVIRONMENT_LOSSES = (*LOSS_NAMES, "overflow")  # what StyleEpisode.step reports; overflow: see its docstring


def next_generated_point(action_mode: str, generated_last: np.ndarray, content_next: np.ndarray,
                         action_mm: np.ndarray, content_last: np.ndarray | None = None,
                         offset_limit_mm: float = float("inf")) -> np.ndarray:
    """G[t+1] from the action.

    - ``velocity`` (thesis): G[t+1] = G[t] + a.
    - ``content_offset``: G[t+1] = C[t+1] + a, an offset from the known next content point.
    - ``content_velocity``: G[t+1] = G[t] + (C[t+1] - C[t]) + a, a velocity relative to the content's, with the
      offset G - C kept within ``offset_limit_mm`` per axis; zero actions follow the content at a fixed offset.
    """
    if action_mode == "velocity":
        return generated_last + action_mm
    if action_mode == "content_offset":
        return content_next + action_mm
    if action_mode == "content_velocity":
        if content_last is None:
            raise ValueError("action_mode 'content_velocity' needs content_last")
        offset = np.clip(generated_last - content_last + action_mm, -offset_limit_mm, offset_limit_mm)
        return content_next + offset
    raise ValueError(f"unknown action_mode {action_mode!r} (use one of {', '.join(ACTION_MODES)})")


def content_walk(rng: np.random.Generator, preset: Preset, steps: int | None = None) -> np.ndarray:
    """A (steps or window_steps, 3) random piecewise constant-velocity walk from the origin, in mm."""
    low, high = preset.content_speed_mm

    def new_velocity() -> np.ndarray:
        if rng.random() < preset.content_pause_probability:
            return np.zeros(3)
        direction = rng.normal(size=3)
        return direction / np.linalg.norm(direction) * rng.uniform(low, high)

    points = np.zeros((steps or preset.window_steps, 3))
    velocity = new_velocity()
    for t in range(1, len(points)):
        if rng.random() < preset.content_turn_probability:
            velocity = new_velocity()
        points[t] = points[t - 1] + velocity
    return points


class StyleEpisode:
    """A gym-like environment: ``reset() -> obs``, ``step(action) -> obs, reward, done, losses``.

    An observation is ``(content, generated)``, two (window_steps, 3) zero-padded windows in mm.
    """

    def __init__(self, preset: Preset, loss_network: Autoencoder, style_windows: np.ndarray, seed: int) -> None:
        if style_windows.ndim != 3 or style_windows.shape[1:] != (preset.window_steps, 3):
            raise ValueError(f"style windows must be (N, {preset.window_steps}, 3), got {style_windows.shape}")
        self.preset = preset
        self.loss_network = loss_network.eval()
        self.style_windows = style_windows
        self.offset_limits_mm = offset_limits(preset)
        self.kinematic_reference = kinematic_target(torch.as_tensor(style_windows, dtype=torch.float32),
                                                     preset.kinematic_span)
        self.rng = np.random.default_rng(seed)
        self.content = np.zeros((preset.window_steps, 3))
        self.style = np.zeros((preset.window_steps, 3))
        self.generated = np.zeros((1, 3))

    def observation(self) -> tuple[np.ndarray, np.ndarray]:
        n = len(self.generated)
        steps, align = self.preset.window_steps, self.preset.input_alignment
        return pad(self.content[:n + 1], steps, align), pad(self.generated, steps, align)

    def reset(self) -> tuple[np.ndarray, np.ndarray]:
        self.content = (thesis_content if self.preset.content_process == "thesis" else content_walk)(
            self.rng, self.preset)
        self.style = self.style_windows[self.rng.integers(len(self.style_windows))]
        self.generated = np.zeros((1, 3))
        if self.preset.initial_offset_mm > 0:
            self.generated[0] = self.rng.uniform(-self.preset.initial_offset_mm, self.preset.initial_offset_mm, 3)
        return self.observation()

    def step(self, action_mm: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], float, bool, dict[str, float]]:
        """The losses include ``overflow``: the mean squared part of the action, in RT units, that the
        offset limit cut off (content_velocity; 0 otherwise). Weighted by ``reward.overflow``, it teaches
        the actor that pushing against the limit buys nothing."""
        limit = self.preset.action_scale * self.preset.robot_threshold_mm
        action = np.clip(np.asarray(action_mm, dtype=np.float64), -limit, limit)
        n = len(self.generated) + 1
        point = next_generated_point(self.preset.action_mode, self.generated[-1], self.content[n - 1], action,
                                     self.content[n - 2], self.offset_limits_mm[n - 1])
        self.generated = np.vstack([self.generated, point])
        done = n == self.preset.window_steps
        as_batch = lambda x: torch.as_tensor(pad(x, self.preset.window_steps), dtype=torch.float32)[None]  # noqa: E731
        losses = step_losses(self.loss_network, as_batch(self.content), as_batch(self.style),
                             as_batch(self.generated), n, final=done, kinematic_reference=self.kinematic_reference,
                             form=LossForm.of(self.preset))
        value = float(reward(losses, self.preset.reward)[0])
        overflow = 0.0
        if self.preset.action_mode == "content_velocity":
            unclipped = self.generated[-2] + self.content[n - 1] - self.content[n - 2] + action
            overflow = float(np.mean(((unclipped - point) / self.preset.robot_threshold_mm) ** 2))
        value -= self.preset.reward.overflow * overflow
        return self.observation(), value, done, losses.as_floats() | {"overflow": overflow}
