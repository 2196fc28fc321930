import numpy as np

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.content import thesis_content
from policies.npst3.environment import StyleEpisode
from policies.npst3.presets import THESIS


def _changes(points: np.ndarray) -> np.ndarray:
    steps = np.diff(points, axis=0)
    return np.flatnonzero(np.any(np.abs(np.diff(steps, axis=0)) > 1e-12, axis=1))


def test_per_axis_uniform_steps_redrawn_now_and_then():
    points = thesis_content(np.random.default_rng(0), THESIS, 20_000)
    steps = np.diff(points, axis=0)
    assert np.abs(steps).max() <= 6.0 and np.abs(steps).max() > 5.9 and not points[0].any()
    assert abs(float(np.mean(np.abs(steps))) - 3.0) < 0.3  # |U(-6, 6)| averages 3 mm per axis
    redraws = len(_changes(points)) / len(steps)
    assert 0.015 < redraws < 0.025  # p = 0.02 per step


def test_the_thesis_preset_trains_on_it():
    env = StyleEpisode(THESIS, Autoencoder(channels=8), np.zeros((1, 50, 3)), seed=3)
    env.reset()
    steps = np.diff(env.content, axis=0)
    assert np.abs(steps).max() <= 6.0
    # piecewise constant per axis: a random walk of directions would change at every step
    assert len(_changes(env.content)) <= 5
