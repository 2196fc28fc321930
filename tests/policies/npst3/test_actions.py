import dataclasses

import numpy as np
import pytest
import torch

from policies.npst3.actions import (
    action_size,
    check_modes,
    held_offset_mm,
    max_action_mm,
    next_generated_point,
    offset_leak,
    scale_action,
    sliding_window,
    squash,
    unlimited_offset,
)
from policies.npst3.presets import CPU, SLIDING


def test_max_action_is_scale_times_threshold():
    assert max_action_mm(CPU) == pytest.approx(CPU.action_scale * CPU.robot_threshold_mm)


def test_squash_is_identity_near_zero_and_never_reaches_the_limit():
    np.testing.assert_allclose(squash(np.array([0.1, -0.2]), 30.0), [0.1, -0.2], rtol=1e-4)
    far = squash(np.array([1e3, -1e3, 45.0]), 30.0)
    assert np.all(np.abs(far) <= 30.0) and abs(far[2]) < 30.0 - 1.0
    assert np.all(np.diff(squash(np.linspace(-100, 100, 201), 30.0)) > 0)  # smooth and monotonic: no wall
    np.testing.assert_array_equal(squash(np.array([1e6]), float("inf")), [1e6])


def test_squashed_offset_relaxes_without_action_and_cannot_be_held_at_the_limit():
    content = np.zeros(3)
    offset = np.array([25.0, 0, 0])
    for _ in range(20):
        offset = next_generated_point("squashed_velocity", offset, content, np.zeros(3), content, 30.0)
    assert 0 < offset[0] < 20.0  # no absorbing wall: the offset comes back by itself
    held = held_offset_mm(30.0, max_action_mm(SLIDING))
    assert held < 30.0 - 1.0  # the largest action per step cannot pin the offset within 1 mm of the limit
    offset = np.zeros(3)
    for _ in range(200):
        offset = next_generated_point("squashed_velocity", offset, content, np.full(3, max_action_mm(SLIDING)),
                                      content, 30.0)
    np.testing.assert_allclose(offset, held, atol=1e-6)


def test_a_leaking_offset_decays_by_lambda_per_step_and_sums_its_actions():
    """With offset_leak_time_s T the offset keeps exp(-1 / (rate_hz T)) of itself each step: with no action it
    decays geometrically, under a constant action a it settles at a / (1 - lambda), a leaky sum."""
    preset = dataclasses.replace(SLIDING, offset_leak_time_s=0.5)
    leak = offset_leak(preset)
    assert leak == pytest.approx(np.exp(-1.0 / (10.0 * 0.5)))
    assert offset_leak(SLIDING) == 1.0
    content_last, content_next = np.array([1.0, 2.0, 3.0]), np.array([2.0, 2.0, 5.0])
    offset = np.array([8.0, -4.0, 0.0])
    for n in range(1, 6):
        point = next_generated_point("content_velocity", content_last + offset, content_next, np.zeros(3),
                                     content_last, float("inf"), leak)
        offset = point - content_next
        np.testing.assert_allclose(offset, np.array([8.0, -4.0, 0.0]) * leak ** n)
    offset = np.zeros(3)
    for _ in range(300):
        offset = next_generated_point("content_velocity", offset, np.zeros(3), np.full(3, 2.0), np.zeros(3),
                                      float("inf"), leak)
    np.testing.assert_allclose(offset, 2.0 / (1.0 - leak), rtol=1e-6)
    assert held_offset_mm(float("inf"), 2.0, leak) == pytest.approx(2.0 / (1.0 - leak))
    offset = np.zeros(3)
    for _ in range(300):
        offset = next_generated_point("squashed_velocity", offset, np.zeros(3), np.full(3, 18.0), np.zeros(3), 30.0,
                                      leak)
    np.testing.assert_allclose(offset, held_offset_mm(30.0, 18.0, leak), atol=1e-6)
    assert held_offset_mm(30.0, 18.0, leak) < held_offset_mm(30.0, 18.0)
    unlimited = unlimited_offset(torch.tensor([[5.0, 0, 0]]), torch.zeros(1, 3), torch.tensor([[1.0, 0, 0]]),
                                 torch.zeros(1, 3), leak)
    assert float(unlimited[0, 0]) == pytest.approx(5.0 * leak + 1.0)
    with pytest.raises(ValueError, match="offset_leak_time_s must be positive"):
        dataclasses.replace(SLIDING, offset_leak_time_s=0.0)


def test_clip_mode_is_absorbing_where_the_squash_is_not():
    content = np.zeros(3)
    clipped = next_generated_point("content_velocity", np.array([17.0, 0, 0]), content, np.array([9.0, 0, 0]),
                                   content, 17.0)
    assert clipped[0] == 17.0
    with pytest.raises(ValueError, match="content_last"):
        next_generated_point("squashed_velocity", np.zeros(3), content, np.zeros(3))
    with pytest.raises(ValueError, match="unknown action_mode"):
        next_generated_point("teleport", np.zeros(3), content, np.zeros(3), content)


def test_the_tempo_holds_generated_still_follows_or_doubles_the_pace():
    generated, content_last, content_next = np.array([3.0, -2.0, 1.0]), np.zeros(3), np.array([7.0, 0.0, 0.0])
    move = lambda action: next_generated_point("squashed_tempo", generated, content_next, np.asarray(action),
                                               content_last, 30.0)
    held = move([0.0, 0.0, 0.0, -1.0])
    np.testing.assert_allclose(held, generated, atol=0.05)  # still, but for the squash's pull of a small offset
    np.testing.assert_allclose(move([1.0, 0.0, 0.0, 0.0]),  # no tempo: the squashed velocity mode
                               next_generated_point("squashed_velocity", generated, content_next,
                                                    np.array([1.0, 0.0, 0.0]), content_last, 30.0))
    twice = move([0.0, 0.0, 0.0, 1.0]) - generated
    assert twice[0] == pytest.approx(7.0 + 30.0 * np.tanh((3.0 + 14.0 - 7.0) / 30.0) - 3.0)  # 2 x 7 mm, squashed
    np.testing.assert_allclose(unlimited_offset(generated, content_next, np.array([0.0, 0, 0, -1.0]), content_last),
                               generated - content_next)  # before the squash, exactly still
    assert action_size("squashed_tempo") == 4 and action_size("squashed_velocity") == 3
    scaled = scale_action(torch.tensor([[10.0, -10.0, 0.0, -10.0]]), 18.0, "squashed_tempo")
    np.testing.assert_allclose(scaled.numpy(), [[18.0, -18.0, 0.0, -1.0]], atol=1e-5)  # the tempo is not in mm


def test_sliding_window_takes_the_newest_samples():
    history = np.arange(10)[:, None] * np.ones(3)
    np.testing.assert_array_equal(sliding_window(history, 4, 50)[:, 0], [0, 1, 2, 3])
    np.testing.assert_array_equal(sliding_window(history, 10, 3)[:, 0], [7, 8, 9])


@pytest.mark.parametrize("change, message", [
    (dict(action_mode="velocity"), "action mode anchored to the content"),
    (dict(input_alignment="left"), "input_alignment"),
    (dict(offset_limit_end_mm=10.0), "taper"),
    (dict(episode_steps=20), "episode_steps"),
    (dict(window_mode="tumbling"), "window_mode"),
    (dict(action_mode="teleport"), "action_mode"),
    (dict(action_mode="squashed_tempo"), "needs trainer 'backprop'"),
    (dict(action_mode="content_offset", offset_leak_time_s=1.0), "offset_leak_time_s needs an offset action mode"),
])
def test_check_modes_names_what_cannot_work(change, message):
    with pytest.raises(ValueError, match=message):
        check_modes(dataclasses.replace(SLIDING, **change))
    check_modes(SLIDING)
    check_modes(CPU)
