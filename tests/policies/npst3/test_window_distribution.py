import dataclasses

import numpy as np
import pytest
import torch

from policies.npst3.presets import BACKPROP, SLIDING
from policies.npst3.window_distribution import (
    energy_distance,
    relative_speeds,
    sorted_short_profiles,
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


def test_in_logarithms_a_missing_pause_costs_as_much_as_a_missing_burst():
    steady = torch.full((200, 20, 1), 5.0, dtype=torch.float64).cumsum(1).expand(-1, -1, 3) / 3 ** 0.5
    def with_steps(value):  # the steady windows with their first three steps at ``value`` mm instead
        steps = torch.diff(steady, dim=1).clone()
        steps[:, :3] *= value / 5.0
        return torch.cat([steady[:, :1], steady[:, :1] + steps.cumsum(1)], 1)
    paused, burst = with_steps(0.2), with_steps(25.0)
    linear = [float(energy_distance(sorted_speed_profiles(w), sorted_speed_profiles(steady))) for w in (paused, burst)]
    logs = [float(energy_distance(sorted_speed_profiles(w, 0.5), sorted_speed_profiles(steady, 0.5)))
            for w in (paused, burst)]
    assert linear[1] > 4 * linear[0]  # in millimetres the pause hardly counts
    assert logs[0] > 0.5 * logs[1]  # in logarithms it weighs about as much as the burst
    with pytest.raises(ValueError, match="distribution_log_speed_floor_mm"):
        dataclasses.replace(BACKPROP, distribution_log_speed_floor_mm=-1.0)


def test_relative_speeds_read_the_rhythm_around_the_styled_pace_not_the_pace():
    t = torch.arange(21, dtype=torch.float64)
    line = torch.stack([t, 0 * t, 0 * t], dim=1)[None]  # 1 mm per step
    stop_go = line.clone()
    stop_go[0, 1:, 0] = torch.cumsum(torch.tensor([0.0, 2.0] * 10, dtype=torch.float64), 0)  # same pace, in bursts
    fast = relative_speeds(5 * stop_go, 5 * line, floor_mm=0.1)
    torch.testing.assert_close(fast, relative_speeds(stop_go, line, floor_mm=0.1))  # the pace cancels
    assert fast.min() == 0.0 and float(fast.max()) == pytest.approx(2.0)
    still = relative_speeds(stop_go, 0 * line, floor_mm=0.5)  # an operator standing still: over the floor
    assert float(still.max()) == pytest.approx(4.0)
    short = sorted_short_profiles(torch.arange(7.0)[None].flip(1), 3)  # the oldest step (6) is left over
    torch.testing.assert_close(short, torch.tensor([[3.0, 4.0, 5.0], [0.0, 1.0, 2.0]]))
    with pytest.raises(ValueError, match="distribution_relative"):
        dataclasses.replace(BACKPROP, distribution_relative="both")
