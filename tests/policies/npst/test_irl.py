"""Deep MaxEnt IRL: the reward ranks the demonstrated feature first with the thesis' few iterations."""

import numpy as np
import pytest

from policies.npst.demonstrators import demonstrate
from policies.npst.irl import expected_visits, maxent_irl, soft_policy
from policies.npst.latent import latent_mdp
from policies.npst.presets import POLICIES, get_preset
from tests.npst_helpers import one_torch_thread  # noqa: F401 - autouse fixture


@pytest.mark.parametrize("task", ["catch", "grid"])
@pytest.mark.parametrize("policy", POLICIES)
def test_reward_prefers_the_demonstrated_feature(task, policy):
    preset = get_preset("fast", task)
    mdp = latent_mdp(preset, policy)
    result = maxent_irl(mdp, demonstrate(preset, policy, mdp, 0), preset, preset.iterations_for(policy))
    k = mdp.features.shape[1]
    assert result.by_feature[(1.0,) * k] == 1.0 and result.by_feature[(0.0,) * k] == 0.0
    assert result.history[-1] < result.history[0]  # the visitation mismatch shrinks
    assert result.normalised.min() == 0.0 and result.normalised.max() == 1.0


def test_soft_policy_and_visits_are_distributions():
    preset = get_preset("fast", "catch")
    mdp = latent_mdp(preset, "fall")
    reward = np.random.default_rng(0).random(mdp.n_states)
    policy = soft_policy(mdp, reward, 0.9, 50)
    assert np.allclose(policy.sum(axis=1), 1.0)
    visits = expected_visits(mdp, policy, np.array([0, 5, 7]), horizon=10)
    assert visits.sum() == pytest.approx(10.0)
