import numpy as np
import pytest

from policies.npst3.motion_generator import STYLES, human_motion_corpus, minimum_jerk, procedural_style


def test_minimum_jerk_ends_at_target_smoothly():
    path = minimum_jerk(np.zeros(3), np.array([100.0, 0, 0]), 10)
    np.testing.assert_allclose(path[-1], [100, 0, 0])
    speeds = np.diff(np.r_[0.0, path[:, 0]])
    assert speeds[0] < speeds[4] and speeds[-1] < speeds[5]  # bell-shaped speed


def test_corpus_is_seeded_relative_and_within_rt():
    a = human_motion_corpus(200, seed=3)
    b = human_motion_corpus(200, seed=3)
    assert a.shape == (200, 50, 3)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, human_motion_corpus(200, seed=4))
    np.testing.assert_allclose(a[:, 0], 0.0)
    assert np.abs(a).max() <= 300.0 + 1e-9


def test_styles_differ_in_the_expected_directions():
    speed = {s: np.linalg.norm(np.diff(procedural_style(s, 30, seed=0), axis=0), axis=1).mean() for s in STYLES}
    assert speed["angry"] > speed["calm"] and speed["happy"] > speed["sad"]
    assert speed["angry"] > speed["sad"] and speed["happy"] > speed["calm"]
    assert procedural_style("calm", 30, seed=0).shape == (300, 3)
    with pytest.raises(ValueError, match="no procedural generator"):
        procedural_style("proud")
