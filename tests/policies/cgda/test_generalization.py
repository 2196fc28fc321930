import numpy as np
import pytest

from policies.cgda.config import GeneralizationConfig
from policies.cgda.features import FeatureTrajectory
from policies.cgda.generalization import action_from_goals, generalize, goal_count, interval_averages, linear_action


def test_goal_count_rounds_each_duration_up_before_the_mean():
    assert goal_count([30.0, 30.0], 10.0) == 3
    assert goal_count([5.0], 10.0) == 1
    # mean 26.6 s gives 8 goals of 3 s; each rounded up first (27, 26, 27, 27 -> 26.75 -> 26) still 8,
    # but (27, 27, 27, 28 -> 27.25 -> 27) gives 9
    assert goal_count([26.9, 25.5, 26.1, 26.6], 3.0) == 8
    assert goal_count([26.1, 26.2, 26.3, 27.4], 3.0) == 9
    assert goal_count([26.1, 26.2, 26.3, 27.4], 3.0) > int(np.mean([26.1, 26.2, 26.3, 27.4]) // 3)
    with pytest.raises(ValueError):
        goal_count([], 3.0)


def _staircase(duration: float, rate_hz: float, levels: np.ndarray, noise: float, rng) -> FeatureTrajectory:
    """A demonstration that holds levels[i] during the i-th of len(levels) equal intervals."""
    times = np.sort(rng.uniform(0, duration, size=int(duration * rate_hz)))
    times = np.concatenate([[0.0], times, [duration]])
    index = np.minimum((times / duration * len(levels)).astype(int), len(levels) - 1)
    return FeatureTrajectory(times, levels[index] + rng.normal(scale=noise, size=(len(times), levels.shape[1])))


def test_generalization_of_synthetic_demonstrations_recovers_the_known_goals():
    rng = np.random.default_rng(0)
    levels = np.stack([np.linspace(6.25, 100, 4), np.linspace(-1, 1, 4)], axis=1)  # two features, four goals
    demos = [_staircase(duration, rate, levels, 0.0, rng) for duration, rate in ((35.0, 20.0), (45.0, 7.0), (40.0, 13.0))]
    action = generalize(demos, GeneralizationConfig(t_min_s=10.0))
    assert action.d_time == pytest.approx(40.0)
    assert action.n == 4
    assert np.allclose(action.goals, levels)
    assert np.allclose(action.nodes, [0.125, 0.375, 0.625, 0.875])
    assert np.allclose(action.sample(action.nodes), levels)  # the RBF passes through the goals
    assert np.allclose(action.start, levels[0])


def test_interval_averages_of_a_linear_feature_are_the_interval_centres():
    demos = []
    for duration in (50.0, 70.0):
        t = np.linspace(0.0, duration, 20001)
        demos.append(FeatureTrajectory(t, 100.0 * t / duration))
    averages = interval_averages(demos, 5)
    assert np.allclose(averages[:, 0], 100.0 * (np.arange(5) + 0.5) / 5, atol=0.01)


def test_noise_averages_out():
    rng = np.random.default_rng(1)
    levels = np.array([[1.0], [2.0], [3.0]])
    demos = [_staircase(30.0, 200.0, levels, 0.5, rng) for _ in range(4)]
    assert np.allclose(generalize(demos).goals, levels, atol=0.05)


def test_an_interval_without_samples_is_an_error():
    demo = FeatureTrajectory(np.array([0.0, 100.0]), np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match="hold no sample"):
        interval_averages([demo], 10)


def test_linear_action_rises_one_step_per_goal():
    action = linear_action([0.0], [100.0], 16)
    assert action.n == 16
    assert np.allclose(action.goals[:, 0], 6.25 * np.arange(1, 17))
    assert np.allclose(action.with_start()[0], [0.0])
    with pytest.raises(ValueError):
        action.sample(np.array([0.5]))
    assert action_from_goals([0.0], [1.0, 2.0]).goals.shape == (2, 1)


def test_through_end_appends_where_the_demonstrations_ended():
    times = np.linspace(0.0, 30.0, 301)
    demos = [FeatureTrajectory(times, 100.0 * times / 30.0), FeatureTrajectory(times, 100.0 * (times / 30.0) ** 2)]
    action = generalize(demos, GeneralizationConfig(t_min_s=10.0))
    assert action.goals[-1, 0] < 100.0  # an interval's average stops short of the end
    extended = action.through_end()
    assert extended.n == action.n + 1 and extended.goals[-1, 0] == pytest.approx(100.0)
    assert np.array_equal(extended.goals[:-1], action.goals) and extended.nodes[-1] == 1.0
    with pytest.raises(ValueError):
        linear_action([0.0], [1.0], 3).through_end()
