import numpy as np
import pytest

from policies.cgda.features import FeatureTrajectory
from policies.cgda.gmr import GaussianMixture, time_feature_data


def test_em_recovers_two_well_separated_phases():
    rng = np.random.default_rng(0)
    t = rng.uniform(0.0, 1.0, 4000)
    y = np.where(t < 0.5, 1.0, -1.0) + rng.normal(scale=0.05, size=t.size)
    mixture = GaussianMixture.fit(np.column_stack([t, y]), 2)
    order = np.argsort(mixture.means[:, 0])
    assert np.allclose(mixture.means[order, 1], [1.0, -1.0], atol=0.02)
    assert np.allclose(mixture.weights, 0.5, atol=0.03)
    assert np.allclose(np.sqrt(mixture.covariances[order, 1, 1]), 0.05, atol=0.01)
    assert mixture.regress(np.array([0.1, 0.9])) == pytest.approx(np.array([[1.0], [-1.0]]), abs=0.03)


def test_gmr_follows_demonstrations_of_a_curve_and_more_components_fit_better():
    demos = []
    for duration in (8.0, 10.0, 12.0):
        times = np.linspace(0.0, duration, 120)
        phase = times / duration
        demos.append(FeatureTrajectory(times, np.column_stack([np.sin(np.pi * phase), phase ** 2])))
    data = time_feature_data(demos)
    assert data.shape == (360, 3) and data[:, 0].min() == 0.0 and data[:, 0].max() == 1.0
    tau = np.linspace(0.05, 0.95, 19)
    truth = np.column_stack([np.sin(np.pi * tau), tau ** 2])
    errors = [np.abs(GaussianMixture.fit(data, k, regularization=1e-8).regress(tau) - truth).max() for k in (1, 6)]
    assert errors[1] < 0.05 < errors[0]


def test_too_few_samples_is_a_clear_error():
    with pytest.raises(ValueError, match="too few"):
        GaussianMixture.fit(np.zeros((5, 3)), 3)
