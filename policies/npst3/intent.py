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

With ``intent_source: window`` the intent is a learned code instead, one per training style window: each
training episode is scored against one window, and the actor reads that window's code, so it can learn a
motion per window rather than the one motion nearest all of them. Online :class:`WindowCodeSchedule` walks
through the codes of windows drawn at random, holding each and blending linearly into the next.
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


class WindowCodeSchedule:
    """Online intent of an actor with window codes: codes (K, C) of windows drawn at random, one after another,
    each held ``hold_steps`` steps and then blended linearly into the next over ``blend_steps``; seeded once,
    and after ``reset`` it starts again from a newly drawn window (the random stream goes on)."""

    def __init__(self, codes: np.ndarray, hold_steps: int, blend_steps: int, seed: int = 0) -> None:
        codes = np.asarray(codes, dtype=np.float64)
        if codes.ndim != 2 or len(codes) < 1 or hold_steps < 0 or blend_steps < 0 or hold_steps + blend_steps < 1:
            raise ValueError(f"a window code schedule needs a (windows, channels) table and a code that lasts at "
                             f"least one step, got shape {codes.shape}, hold {hold_steps} and blend {blend_steps}")
        self.codes = codes
        self.channels = codes.shape[1]
        self.hold_steps, self.blend_steps = int(hold_steps), int(blend_steps)
        self._rng = np.random.default_rng(seed)
        self._current = self._next = 0
        self._step = -1  # -1: draw the first window at the next step

    def reset(self) -> None:
        self._step = -1

    def _draw(self) -> int:
        return int(self._rng.integers(len(self.codes)))

    def step(self) -> np.ndarray:
        if self._step < 0:
            self._current, self._next, self._step = self._draw(), self._draw(), 0
        elif self._step >= self.hold_steps + self.blend_steps:
            self._current, self._next, self._step = self._next, self._draw(), 0
        blended = 0.0 if self.blend_steps == 0 else min(1.0, max(0.0, (self._step - self.hold_steps) / self.blend_steps))
        self._step += 1
        return (1.0 - blended) * self.codes[self._current] + blended * self.codes[self._next]


def online_intent(policy, seed: int) -> IntentProcess | WindowCodeSchedule | None:
    """The intent an actor reads online: None without an intent input, else its process or its codes' schedule."""
    channels = getattr(policy, "intent_channels", 0)
    if not channels:
        return None
    codes = getattr(policy, "window_codes", None)
    if codes is None:
        return IntentProcess(channels, policy.intent_decay, seed)
    return WindowCodeSchedule(codes.detach().cpu().numpy(), policy.intent_hold_steps, policy.intent_blend_steps, seed)
