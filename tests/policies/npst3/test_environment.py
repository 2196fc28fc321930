import dataclasses

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.environment import StyleEpisode, content_walk, next_generated_point
from policies.npst3.presets import CPU, THESIS, offset_limits


def _env(preset=THESIS, seed=0):
    styles = np.cumsum(np.random.default_rng(0).normal(size=(4, 50, 3)), axis=1)
    return StyleEpisode(preset, Autoencoder(channels=8), styles - styles[:, :1], seed)


def test_content_walk_is_piecewise_constant_velocity():
    walk = content_walk(np.random.default_rng(1), THESIS)
    assert walk.shape == (50, 3) and np.all(walk[0] == 0)
    velocity = np.diff(walk, axis=0)
    changes = np.sum(np.any(np.abs(np.diff(velocity, axis=0)) > 1e-9, axis=1))
    assert changes < 20
    speeds = np.linalg.norm(velocity, axis=1)
    assert speeds.max() <= THESIS.content_speed_mm[1] + 1e-9


def test_episode_reveals_content_one_step_ahead_and_lasts_49_steps():
    env = _env()
    content, generated = env.reset()
    assert np.count_nonzero(np.any(content != 0, axis=1)) <= 1 and not generated.any()
    np.testing.assert_allclose(content[1], env.content[1])
    steps, done, losses = 0, False, {}
    while not done:
        (content, generated), reward, done, losses = env.step(np.array([1.0, 0, 0]))
        steps += 1
        n = len(env.generated)
        np.testing.assert_allclose(generated[:n], env.generated)
        np.testing.assert_allclose(content[:min(n + 1, 50)], env.content[:min(n + 1, 50)])
        assert reward <= 0
        if not done:
            assert losses["ep"] == 0.0
    assert steps == 49 and len(env.generated) == 50 and losses["ep"] > 0
    np.testing.assert_allclose(env.generated[-1], [49.0, 0, 0])


def test_actions_are_clipped_right_alignment_and_offset_mode():
    env = _env(dataclasses.replace(CPU, action_mode="velocity", initial_offset_mm=0.0))
    env.reset()
    env.step(np.array([1000.0, 0, 0]))
    assert env.generated[-1, 0] == pytest.approx(CPU.action_scale * 300.0)
    content, generated = env.observation()
    np.testing.assert_allclose(generated[-1], env.generated[-1])  # CPU preset: newest sample last
    np.testing.assert_allclose(content[-1], env.content[2])
    np.testing.assert_allclose(next_generated_point("content_offset", np.zeros(3), np.ones(3), np.ones(3)), [2, 2, 2])
    with pytest.raises(ValueError):
        next_generated_point("teleport", np.zeros(3), np.ones(3), np.ones(3))


def test_content_velocity_actions_follow_the_content_within_the_offset_limit():
    content_last, content_next = np.array([10.0, 0, 0]), np.array([13.0, 0, 0])
    generated_last = np.array([12.0, 1.0, 0])  # offset (2, 1, 0)
    zero = next_generated_point("content_velocity", generated_last, content_next, np.zeros(3), content_last, 5.0)
    np.testing.assert_allclose(zero, [15.0, 1.0, 0])  # the content's step, offset kept
    pushed = next_generated_point("content_velocity", generated_last, content_next, np.array([9.0, -1.0, 0]),
                                  content_last, 5.0)
    np.testing.assert_allclose(pushed, [18.0, 0.0, 0])  # offset 11 clipped to the 5 mm limit
    with pytest.raises(ValueError, match="content_last"):
        next_generated_point("content_velocity", generated_last, content_next, np.zeros(3))


def test_the_offset_limit_narrows_towards_the_end_of_an_episode():
    env = _env(dataclasses.replace(CPU, offset_limit_mm=30.0, offset_limit_end_mm=12.0, offset_taper_steps=10,
                                   initial_offset_mm=0.0))
    env.reset()
    widest = []
    for _ in range(CPU.episode_steps):
        env.step(np.array([18.0, -18.0, 18.0]))  # always pushing outwards, as hard as allowed
        widest.append(np.abs(env.generated[-1] - env.content[len(env.generated) - 1]).max())
    assert max(widest) == pytest.approx(30.0) and widest[-1] == pytest.approx(12.0)
    assert np.all(np.diff(widest[-10:]) < 0)  # narrowing step by step, not at once
    assert offset_limits(CPU) == (CPU.offset_limit_mm,) * CPU.window_steps  # the cpu preset does not narrow


def test_seeded():
    a, b = _env(seed=5), _env(seed=5)
    np.testing.assert_array_equal(a.reset()[0], b.reset()[0])
    np.testing.assert_array_equal(a.content, b.content)


def test_initial_offset():
    env = _env(dataclasses.replace(CPU, initial_offset_mm=15.0))
    _, generated = env.reset()
    assert 0 < np.abs(env.generated[0]).max() <= 15.0
    np.testing.assert_allclose(generated[-1], env.generated[0])


def test_overflow_is_the_part_of_the_action_the_offset_limit_cut_off():
    base = dataclasses.replace(CPU, offset_limit_mm=5.0, initial_offset_mm=0.0)
    rewards = {}
    for weight in (0.0, 100.0):
        torch.manual_seed(0)  # the same loss network
        env = _env(dataclasses.replace(base, reward=dataclasses.replace(CPU.reward, overflow=weight)), seed=2)
        env.reset()
        _, inside, _, losses = env.step(np.array([3.0, 0, 0]))
        assert losses["overflow"] == 0.0
        _, pushed, _, losses = env.step(np.array([9.0, 0, 0]))  # offset 3 + 9 = 12, cut to 5: 7 mm cut off
        assert losses["overflow"] == pytest.approx((7.0 / 300.0) ** 2 / 3)
        rewards[weight] = pushed
    assert rewards[100.0] == pytest.approx(rewards[0.0] - 100.0 * (7.0 / 300.0) ** 2 / 3, abs=1e-5)
    env = _env()
    env.reset()
    assert env.step(np.array([50.0, 0, 0]))[3]["overflow"] == 0.0  # velocity actions have no offset limit
