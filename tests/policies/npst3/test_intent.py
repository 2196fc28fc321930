import dataclasses

import numpy as np
import pytest

from policies.npst3.intent import IntentProcess, intent_decay, intent_sequences
from policies.npst3.presets import BACKPROP, SLIDING

PRESET = dataclasses.replace(BACKPROP, intent_channels=3, intent_time_constant_s=0.5)


def test_the_intent_has_unit_variance_and_forgets_over_its_time_constant():
    a = intent_decay(PRESET)
    assert a == pytest.approx(np.exp(-1 / 5))  # 10 Hz, 0.5 s
    z = intent_sequences(np.random.default_rng(0), PRESET, 400, 60)
    assert z.shape == (400, 60, 3)
    assert z[:, 0].std() == pytest.approx(1.0, abs=0.05) and z[:, -1].std() == pytest.approx(1.0, abs=0.05)
    for lag in (1, 5, 10):  # the autocorrelation of an Ornstein-Uhlenbeck process: a ** lag
        correlation = np.mean(z[:, 20] * z[:, 20 + lag])
        assert correlation == pytest.approx(a ** lag, abs=0.06)


def test_the_online_process_draws_what_training_draws_for_the_same_seed():
    online = IntentProcess(PRESET.intent_channels, intent_decay(PRESET), seed=5)
    steps = np.array([online.step() for _ in range(30)])
    np.testing.assert_allclose(steps, intent_sequences(np.random.default_rng(5), PRESET, 1, 30)[0], atol=1e-12)


def test_a_reset_starts_afresh_without_replaying_the_same_intent():
    online = IntentProcess(2, 0.9, seed=1)
    before = np.array([online.step() for _ in range(5)])
    online.reset()
    after = np.array([online.step() for _ in range(5)])
    assert not np.allclose(before, after)


def test_the_intent_needs_the_backprop_trainer_and_sliding_windows():
    with pytest.raises(ValueError, match="intent_channels needs trainer 'backprop'"):
        dataclasses.replace(SLIDING, intent_channels=2)  # a TD3 preset
    with pytest.raises(ValueError, match="intent_time_constant_s must be positive"):
        dataclasses.replace(PRESET, intent_time_constant_s=0.0)
    with pytest.raises(ValueError, match="at least one channel"):
        IntentProcess(0, 0.5)
