"""One NPST3 training episode: follow a content walk, revealed one step ahead, in a given style.

Content C is a random constant-velocity walk that changes direction (or pauses) now and then; the
style window S is one demonstration window. The generated trajectory G starts at the origin (or a
random offset from it); each step adds one point G[t+1] from the action (policies/npst3/actions.py),
while C is known up to C[t+1] (as in teleoperation, the operator's target is known one step before
the robot must reach it). The reward of a step is the NPST3 reward of the trajectories so far; the
last step adds the endpoint loss.

With ``window_mode='restart'`` an episode is one 50-sample window (49 steps). With ``'sliding'`` it
is ``episode_steps`` long, and both what the actor sees and what the losses score are the newest 50
samples, measured from the content's first sample in that window: the policy learns to style a
stream with no window starts, as the daemon then runs it.
"""

from __future__ import annotations

import numpy as np
import torch

from policies.npst3.actions import (
    OFFSET_MODES,
    check_modes,
    max_action_mm,
    next_generated_point,
    offset_leak,
    sliding_window,
    unlimited_offset,
)
from policies.npst3.autoencoder import Autoencoder
from policies.npst3.content import thesis_content
from policies.npst3.losses import (
    LOSS_NAMES,
    LossForm,
    episode_kinematic_reference,
    kinematic_target,
    reward,
    step_losses,
)
from policies.npst3.presets import Preset, offset_limits
from policies.npst3.trajectories import pad

ENVIRONMENT_LOSSES = (*LOSS_NAMES, "overflow")  # what StyleEpisode.step reports; overflow: see its docstring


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
        check_modes(preset)
        self.preset = preset
        self.sliding = preset.window_mode == "sliding"
        self.loss_network = loss_network.eval()
        self.style_windows = style_windows
        self.offset_limits_mm = offset_limits(preset)
        self.offset_leak = offset_leak(preset)
        self.loss_form = LossForm.of(preset)
        # samples of an episode's content: one window, or the whole sliding stream
        self.episode_samples = preset.episode_steps + 1 if self.sliding else preset.window_steps
        self.pooled_kinematic_reference = kinematic_target(torch.as_tensor(style_windows, dtype=torch.float32),
                                                           preset.kinematic_span)
        self.rng = np.random.default_rng(seed)
        self.content = np.zeros((preset.window_steps, 3))
        self.style = np.zeros((preset.window_steps, 3))
        self.generated = np.zeros((1, 3))
        self._reference_of: tuple[np.ndarray, torch.Tensor] | None = None  # (the style window, its reference)

    def kinematic_reference(self) -> torch.Tensor:
        """What the kinematic term compares G with in this episode (preset field ``kinematic_reference``);
        computed once per style window (about 2 ms), not at every step."""
        if self._reference_of is None or self._reference_of[0] is not self.style:
            self._reference_of = (self.style, episode_kinematic_reference(
                self.preset.kinematic_reference, self.pooled_kinematic_reference,
                torch.as_tensor(self.style, dtype=torch.float32), self.preset.kinematic_span))
        return self._reference_of[1]

    def observation(self) -> tuple[np.ndarray, np.ndarray]:
        n = len(self.generated)
        steps, align = self.preset.window_steps, self.preset.input_alignment
        if not self.sliding:
            return pad(self.content[:n + 1], steps, align), pad(self.generated, steps, align)
        origin = self.content[max(0, n + 1 - steps)]
        return (pad(sliding_window(self.content, n + 1, steps) - origin, steps, align),
                pad(sliding_window(self.generated, n, steps - 1) - origin, steps, align))

    def reset(self) -> tuple[np.ndarray, np.ndarray]:
        self.content = (thesis_content if self.preset.content_process == "thesis" else content_walk)(
            self.rng, self.preset, self.episode_samples)
        self.style = self.style_windows[self.rng.integers(len(self.style_windows))]
        self.generated = np.zeros((1, 3))
        if self.preset.initial_offset_mm > 0:
            self.generated[0] = self.rng.uniform(-self.preset.initial_offset_mm, self.preset.initial_offset_mm, 3)
        return self.observation()

    def step(self, action_mm: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], float, bool, dict[str, float]]:
        """The losses include ``overflow``: the mean squared part of the action, in RT units, that the
        offset limit cut off (offset action modes; 0 otherwise). Weighted by ``reward.overflow``, it
        teaches the actor that pushing against the limit buys nothing."""
        preset = self.preset
        limit = max_action_mm(preset)
        action = np.clip(np.asarray(action_mm, dtype=np.float64), -limit, limit)
        n = len(self.generated) + 1
        limit_index = min(n, preset.window_steps) - 1  # a sliding window's newest sample is its last
        point = next_generated_point(preset.action_mode, self.generated[-1], self.content[n - 1], action,
                                     self.content[n - 2], self.offset_limits_mm[limit_index], self.offset_leak)
        self.generated = np.vstack([self.generated, point])
        done = n == len(self.content)
        content, generated, length = self._scored_windows(n)
        as_batch = lambda x: torch.as_tensor(pad(x, preset.window_steps), dtype=torch.float32)[None]  # noqa: E731
        losses = step_losses(self.loss_network, as_batch(content), as_batch(self.style), as_batch(generated),
                             length, final=done, kinematic_reference=self.kinematic_reference(),
                             form=self.loss_form)
        value = float(reward(losses, preset.reward)[0])
        overflow = 0.0
        if preset.action_mode in OFFSET_MODES:
            unlimited = self.content[n - 1] + unlimited_offset(self.generated[-2], self.content[n - 1], action,
                                                               self.content[n - 2], self.offset_leak)
            overflow = float(np.mean(((unlimited - point) / preset.robot_threshold_mm) ** 2))
        value -= preset.reward.overflow * overflow
        return self.observation(), value, done, losses.as_floats() | {"overflow": overflow}

    def _scored_windows(self, n: int) -> tuple[np.ndarray, np.ndarray, int]:
        """Content and generated as the losses see them once G holds ``n`` samples, and their length."""
        if not self.sliding:
            return self.content, self.generated, n
        steps = self.preset.window_steps
        origin = self.content[max(0, n - steps)]
        content = sliding_window(self.content, n, steps) - origin
        return content, sliding_window(self.generated, n, steps) - origin, len(content)
