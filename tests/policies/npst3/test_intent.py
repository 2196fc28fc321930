import dataclasses

import numpy as np
import pytest

from policies.npst3.intent import IntentProcess, WindowCodeSchedule, intent_decay, intent_sequences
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


def test_the_window_schedule_holds_each_code_then_blends_it_linearly_into_the_next():
    codes = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    schedule = WindowCodeSchedule(codes, hold_steps=3, blend_steps=4, seed=2)
    steps = np.array([schedule.step() for _ in range(3 * 7)])
    for start in range(0, 21, 7):  # each period: held for 3 steps, then 4 steps a quarter of the way further
        held, blend = steps[start:start + 3], steps[start + 3:start + 7]
        assert (held == held[0]).all() and any(np.array_equal(held[0], c) for c in codes)
        nxt = steps[start + 7] if start + 7 < len(steps) else None
        if nxt is not None:  # the blend ends one step short of the next code, which the next period holds
            np.testing.assert_allclose(blend, held[0] + np.outer(np.arange(4) / 4, nxt - held[0]))
    schedule.reset()
    assert any(np.array_equal(schedule.step(), c) for c in codes)


def test_a_window_schedule_needs_codes_and_a_code_that_lasts():
    with pytest.raises(ValueError, match="window code schedule"):
        WindowCodeSchedule(np.zeros((3, 2)), hold_steps=0, blend_steps=0)
    with pytest.raises(ValueError, match="window code schedule"):
        WindowCodeSchedule(np.zeros(3), hold_steps=1, blend_steps=0)
