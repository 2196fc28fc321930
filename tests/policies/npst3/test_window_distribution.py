import dataclasses

import numpy as np
import pytest
import torch

from policies.npst3.presets import BACKPROP, SLIDING
from policies.npst3.window_distribution import (
    energy_distance,
    sorted_speed_profiles,
    trailing_windows,
    velocity_autocorrelation,
)


def _strokes(rng, count, length=20):
    """Windows of varied speeds: each a random walk with its own step size."""
    steps = rng.normal(size=(count, length - 1, 3)) * rng.uniform(0.5, 5.0, size=(count, 1, 1))
    return torch.as_tensor(np.concatenate([np.zeros((count, 1, 3)), np.cumsum(steps, axis=1)], axis=1))


def test_a_sample_is_at_distance_zero_from_itself_and_one_repeated_window_is_far_from_varied_ones():
    rng = np.random.default_rng(0)
    demonstration = sorted_speed_profiles(_strokes(rng, 200))
    assert float(energy_distance(demonstration, demonstration)) == pytest.approx(0.0, abs=1e-6)
    varied = sorted_speed_profiles(_strokes(rng, 40))  # another draw of the same kind of motion
    # a cycle: the same window again and again, at the demonstration's typical speeds
    cycle = demonstration[torch.argsort(demonstration.mean(dim=1))[100]].repeat(40, 1)
    assert float(energy_distance(cycle, demonstration)) > 3 * float(energy_distance(varied, demonstration))


def test_profiles_ignore_the_order_of_steps_and_the_windows_end_where_the_trajectory_ends():
    window = _strokes(np.random.default_rng(1), 1)
    reversed_steps = torch.cat([window[:, :1], window[:, :1] + torch.cumsum(torch.diff(window, dim=1).flip(1), 1)], 1)
    torch.testing.assert_close(sorted_speed_profiles(window), sorted_speed_profiles(reversed_steps))
    trajectories = torch.arange(2 * 30 * 3, dtype=torch.float64).reshape(2, 30, 3)
    windows = trailing_windows(trajectories, 12, 7)  # ending at samples 30, 23 and 16
    assert windows.shape == (6, 12, 3)
    torch.testing.assert_close(windows[0], trajectories[0, 18:30])
    torch.testing.assert_close(windows[5], trajectories[1, 4:16])
    with pytest.raises(ValueError, match="at least 2"):
        energy_distance(torch.zeros(1, 3), torch.zeros(5, 3))


def test_the_distribution_term_is_for_the_backprop_trainer_only():
    with pytest.raises(ValueError, match="distribution_weight needs trainer 'backprop'"):
        dataclasses.replace(SLIDING, distribution_weight=1.0)
    with pytest.raises(ValueError, match="distribution_every"):
        dataclasses.replace(BACKPROP, distribution_every=0)


def test_the_autocorrelation_of_a_cycle_peaks_at_its_period_and_of_white_steps_stays_near_zero():
    t = torch.arange(60, dtype=torch.float64)
    circle = torch.stack([torch.cos(2 * torch.pi * t / 10), torch.sin(2 * torch.pi * t / 10), 0 * t], dim=1) * 20
    profile = velocity_autocorrelation(circle[None], max_lag=20)[0]
    assert profile.shape == (20,)
    assert float(profile[9]) == pytest.approx(1.0, abs=1e-2) and float(profile[4]) == pytest.approx(-1.0, abs=1e-2)
    walk = torch.as_tensor(np.cumsum(np.random.default_rng(4).normal(size=(50, 60, 3)), axis=1))
    white = velocity_autocorrelation(walk, max_lag=20)
    assert float(white.abs().mean()) < 0.12 and float(white.abs().max()) <= 1.0
    assert velocity_autocorrelation(walk[:, :10], max_lag=20).shape == (50, 7)  # lags up to T - 3
