"""The intent input: a slowly varying random vector the actor reads beside its two windows.

A deterministic actor on sliding windows settles into a limit cycle: the same windows give the same
action, so the motion repeats (docs/experiments.md). A person does not repeat a stroke exactly. With
``intent_channels`` > 0 the actor also reads ``z_t``, an Ornstein-Uhlenbeck process with unit
stationary variance and correlation time ``intent_time_constant_s``,

    z_t = a · z_{t-1} + sqrt(1 - a²) · ε_t,    a = exp(-1 / (rate_hz · time constant)),    ε_t ~ N(0, I),

drawn afresh for every training episode and, online, run on by the policy itself. The trainer
differentiates the return through the rollout with the intent held as data, so the actor learns what
to do with each intent: use it where varying the motion lowers the loss (a distribution of speeds),
ignore it where it does not. Off by default; only the backprop trainer feeds it.
"""

from __future__ import annotations

import math

import numpy as np

from policies.npst3.presets import Preset


def intent_decay(preset: Preset) -> float:
    """a: how much of z_{t-1} is left in z_t, one step (1 / rate_hz) later."""
    return math.exp(-1.0 / (preset.rate_hz * preset.intent_time_constant_s))


def next_intent(previous: np.ndarray | None, decay: float, noise: np.ndarray) -> np.ndarray:
    """z_t from z_{t-1} (None: the first step, drawn from the stationary distribution) and ε_t."""
    if previous is None:
        return noise
    return decay * previous + math.sqrt(1.0 - decay * decay) * noise


def intent_sequences(rng: np.random.Generator, preset: Preset, count: int, steps: int) -> np.ndarray:
    """``count`` independent intent sequences of ``steps`` steps, (count, steps, intent_channels), each
    started from the stationary distribution."""
    decay = intent_decay(preset)
    noise = rng.standard_normal((count, steps, preset.intent_channels))
    sequences = np.empty_like(noise)
    value = None
    for t in range(steps):
        value = sequences[:, t] = next_intent(value, decay, noise[:, t])
    return sequences


class IntentProcess:
    """The same process online, one step per call, seeded once; after ``reset`` it starts afresh from the
    stationary distribution (the random stream goes on, so a reset does not replay the same intent)."""

    def __init__(self, channels: int, decay: float, seed: int = 0) -> None:
        if channels < 1 or not 0.0 <= decay < 1.0:
            raise ValueError(f"an intent process needs at least one channel and a decay in [0, 1), "
                             f"got {channels} and {decay}")
        self.channels = channels
        self.decay = decay
        self._rng = np.random.default_rng(seed)
        self._value: np.ndarray | None = None

    def reset(self) -> None:
        self._value = None

    def step(self) -> np.ndarray:
        self._value = next_intent(self._value, self.decay, self._rng.standard_normal(self.channels))
        return self._value.copy()
