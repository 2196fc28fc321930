import numpy as np
import pytest

from policies.cgda.features import FeatureTrajectory, mean_duration


def test_normalized_times_span_zero_to_one():
    demo = FeatureTrajectory(np.array([10.0, 12.0, 20.0]), np.array([1.0, 2.0, 3.0]))
    assert np.allclose(demo.normalized_times(), [0.0, 0.2, 1.0])
    assert demo.duration == 10.0 and demo.feature_count == 1
    assert demo.values.shape == (3, 1)


def test_mean_duration_is_d_time():
    demos = [FeatureTrajectory(np.array([0.0, d]), np.zeros((2, 2))) for d in (100.0, 160.0)]
    assert mean_duration(demos) == 130.0


@pytest.mark.parametrize("times, values", [([0.0], [1.0]), ([0.0, 1.0], [1.0]), ([1.0, 0.5], [1.0, 2.0]),
                                           ([1.0, 1.0], [1.0, 2.0])])
def test_invalid_trajectories_are_rejected(times, values):
    with pytest.raises(ValueError):
        FeatureTrajectory(np.array(times), np.array(values))
