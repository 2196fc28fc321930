"""What an NPST3 action means: the largest action, the next generated point, and the offset squash.

Training (environment.py) and the daemon's online runtime (online.py) both turn an action into the
next point of the Generated trajectory G through :func:`next_generated_point`, so the two can never
disagree. Actions are millimetres per 10 Hz step, at most ``max_action_mm`` per axis.

Action modes:

- ``velocity`` (thesis): G[t+1] = G[t] + a.
- ``content_offset``: G[t+1] = C[t+1] + a, an offset from the known next content point.
- ``content_velocity``: G[t+1] = C[t+1] + clip(G[t] - C[t] + a, ±L). A velocity relative to the
  content's within a box of half-width L per axis. The clip makes the box walls absorbing: a policy
  that pushes into a wall stays there.
- ``squashed_velocity``: G[t+1] = C[t+1] + L·tanh((G[t] - C[t] + a) / L). The same, but the limit is
  a smooth squash: near zero an action moves the offset by itself, near the limit by less and less,
  and with no action the offset relaxes towards the operator. Holding an offset near L costs a
  steady push, and the largest offset a bounded action can hold is below L (:func:`held_offset_mm`).

In the offset modes ``offset_leak_time_s`` (finite) also decays the offset before the action is added:
G[t] - C[t] becomes λ·(G[t] - C[t]), λ = exp(-1 / (rate_hz · leak time)). The offset is then a leaky
sum of the actions, so an actor that does not see its own motion (``actor_reads_generated`` false)
still returns to the operator by itself instead of wandering off.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
import torch

from policies.npst3.presets import Preset

ACTION_MODES = ("velocity", "content_offset", "content_velocity", "squashed_velocity", "squashed_tempo")
WINDOW_MODES = ("restart", "sliding")
OFFSET_MODES = ("content_velocity", "squashed_velocity", "squashed_tempo")  # modes whose offset is limited
TEMPO_MODES = ("squashed_tempo",)  # modes whose actor has a fourth output, the tempo
# modes whose G is the content plus an offset, so a window need not start anywhere (sliding windows)
ANCHORED_MODES = ("content_offset", *OFFSET_MODES)
Array = TypeVar("Array", np.ndarray, torch.Tensor)


def max_action_mm(preset: Preset) -> float:
    """The per-axis bound of an action: the actor's tanh output times this."""
    return preset.action_scale * preset.robot_threshold_mm


def action_size(action_mode: str) -> int:
    """How many outputs the actor has: three per-axis millimetres, and the tempo in the tempo modes."""
    return 4 if action_mode in TEMPO_MODES else 3


def scale_action(pre_tanh: torch.Tensor, max_action: float, action_mode: str) -> torch.Tensor:
    """The actor's (B, action_size) pre-tanh outputs -> the action: tanh times ``max_action`` mm per axis,
    and the tempo (tempo modes) as tanh alone, in [-1, 1]."""
    bounded = torch.tanh(pre_tanh)
    if action_mode not in TEMPO_MODES:
        return bounded * max_action
    return torch.cat([bounded[:, :3] * max_action, bounded[:, 3:]], dim=1)


def offset_leak(preset: Preset) -> float:
    """λ: the share of the offset left one step later before the action is added (1: no leak)."""
    if math.isinf(preset.offset_leak_time_s):
        return 1.0
    return math.exp(-1.0 / (preset.rate_hz * preset.offset_leak_time_s))


def unlimited_offset(generated_last: Array, content_next: Array, action: Array, content_last: Array,
                     leak: float = 1.0) -> Array:
    """An offset mode's λ·(G[t] - C[t]) + a, plus p·(C[t+1] - C[t]) for an action of four elements (the tempo
    p last): the next offset before its limit."""
    offset = leak * (generated_last - content_last) + action[..., :3]
    if action.shape[-1] == 4:
        offset = offset + action[..., 3:] * (content_next - content_last)
    return offset


def squash(offset_mm: Array, limit_mm: float) -> Array:
    """L·tanh(x / L): the identity near zero, never reaching ±L. An infinite limit is the identity.
    Numpy arrays and torch tensors alike (the backprop trainer differentiates through it)."""
    if math.isinf(limit_mm):
        return offset_mm
    if isinstance(offset_mm, torch.Tensor):  # the differentiable rollout (train_backprop.py)
        return limit_mm * torch.tanh(offset_mm / limit_mm)
    return limit_mm * np.tanh(offset_mm / limit_mm)


def held_offset_mm(limit_mm: float, action_mm: float, leak: float = 1.0) -> float:
    """The largest offset that ``action_mm`` per step can hold against the squash (and the leak λ): the fixed
    point of x = L·tanh((λx + a) / L)."""
    if math.isinf(limit_mm):
        return action_mm / (1.0 - leak) if leak < 1.0 else float("inf")
    offset = 0.0
    for _ in range(200):
        offset = float(squash(np.asarray(leak * offset + action_mm), limit_mm))
    return offset


def next_generated_point(action_mode: str, generated_last: Array, content_next: Array,
                         action_mm: Array, content_last: Array | None = None,
                         offset_limit_mm: float = float("inf"), leak: float = 1.0) -> Array:
    """G[t+1] from G[t], C[t+1], the action and (offset modes) C[t] and λ; see the module docstring. Numpy arrays
    or torch tensors (then batched over the first dimension, and differentiable but for the clip's walls)."""
    if action_mode == "velocity":
        return generated_last + action_mm
    if action_mode == "content_offset":
        return content_next + action_mm
    if action_mode in OFFSET_MODES:
        if content_last is None:
            raise ValueError(f"action_mode {action_mode!r} needs content_last")
        unlimited = unlimited_offset(generated_last, content_next, action_mm, content_last, leak)
        if action_mode == "content_velocity":
            if isinstance(unlimited, torch.Tensor):
                return content_next + unlimited.clamp(-offset_limit_mm, offset_limit_mm)
            return content_next + np.clip(unlimited, -offset_limit_mm, offset_limit_mm)
        return content_next + squash(unlimited, offset_limit_mm)
    raise ValueError(f"unknown action_mode {action_mode!r} (use one of {', '.join(ACTION_MODES)})")


def check_modes(preset: Preset) -> None:
    """A clear error for a preset whose action or window mode is unknown or cannot work."""
    if preset.action_mode not in ACTION_MODES:
        raise ValueError(f"action_mode must be one of {', '.join(ACTION_MODES)}, got {preset.action_mode!r}")
    if preset.action_mode in TEMPO_MODES and preset.trainer != "backprop":
        raise ValueError(f"action_mode {preset.action_mode!r} needs trainer 'backprop': TD3's critic, replay "
                         "buffer and exploration noise take three-dimensional actions")
    if not math.isinf(preset.offset_leak_time_s) and preset.action_mode not in OFFSET_MODES:
        raise ValueError(f"offset_leak_time_s needs an offset action mode ({', '.join(OFFSET_MODES)}), "
                         f"got {preset.action_mode!r}")
    if preset.window_mode not in WINDOW_MODES:
        raise ValueError(f"window_mode must be one of {', '.join(WINDOW_MODES)}, got {preset.window_mode!r}")
    if preset.window_mode == "sliding":
        if preset.action_mode not in ANCHORED_MODES:
            raise ValueError("window_mode 'sliding' needs an action mode anchored to the content "
                             f"({', '.join(ANCHORED_MODES)}): G is anchored to the operator, not to a window start")
        if preset.input_alignment != "right":
            raise ValueError("window_mode 'sliding' needs input_alignment 'right' (the newest sample at a fixed index)")
        if preset.offset_limit_end_mm < preset.offset_limit_mm:
            raise ValueError("window_mode 'sliding' has no window end to taper the offset limit towards: "
                             "leave offset_limit_end_mm unset")
        if preset.episode_steps < preset.window_steps:
            raise ValueError(f"window_mode 'sliding' needs episode_steps >= window_steps ({preset.window_steps}), "
                             f"got {preset.episode_steps}")


def sliding_window(history: np.ndarray, end: int, steps: int) -> np.ndarray:
    """``history[max(0, end - steps) : end]``: the newest ``steps`` samples before ``end``."""
    return history[max(0, end - steps):end]
