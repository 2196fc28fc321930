import dataclasses

import numpy as np
import pytest

from policies.npst3.actions import (
    check_modes,
    held_offset_mm,
    max_action_mm,
    next_generated_point,
    sliding_window,
    squash,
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


def test_clip_mode_is_absorbing_where_the_squash_is_not():
    content = np.zeros(3)
    clipped = next_generated_point("content_velocity", np.array([17.0, 0, 0]), content, np.array([9.0, 0, 0]),
                                   content, 17.0)
    assert clipped[0] == 17.0
    with pytest.raises(ValueError, match="content_last"):
        next_generated_point("squashed_velocity", np.zeros(3), content, np.zeros(3))
    with pytest.raises(ValueError, match="unknown action_mode"):
        next_generated_point("teleport", np.zeros(3), content, np.zeros(3), content)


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
])
def test_check_modes_names_what_cannot_work(change, message):
    with pytest.raises(ValueError, match=message):
        check_modes(dataclasses.replace(SLIDING, **change))
    check_modes(SLIDING)
    check_modes(CPU)
