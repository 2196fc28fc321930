
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.evaluation.reward_share import episode_samples, format_reward_shares, reward_shares
from policies.npst3.evaluation.shapes import evaluation_shapes
from policies.npst3.policy_file import load_policy
from policies.npst3.presets import CPU, SLIDING
from policies.npst3.style_data import style_set
from tests.helpers import REPO

WEIGHTS = REPO / "policies" / "weights"


def test_a_policy_return_is_reported_against_the_direct_optimum_or_skipped():
    policy = load_policy(WEIGHTS / "calm.pt")
    data = style_set(None, policy.info["preset"], ("calm",))
    assert episode_samples(CPU) == CPU.window_steps == 50  # a restarting policy's episode is one window
    assert episode_samples(SLIDING) == SLIDING.episode_steps + 1  # a sliding one's: its steps and the start
    shares = reward_shares({"calm": policy}, data, evaluation_shapes(2 * episode_samples(policy.info["preset"])), contents=("line",), iterations=3)
    if isinstance(shares, str):  # the direct optimisation is not in this tree
        assert "direct_optimization" in shares and "skipped" in format_reward_shares(shares)
        return
    calm = shares["calm"]
    assert calm.policy_return < 0 and calm.bound_return < 0
    assert calm.share == pytest.approx(calm.bound_return / calm.policy_return)  # one content: the ratio itself
    assert "bound / policy" in format_reward_shares(shares) and "(line, one" in format_reward_shares(shares)
    with pytest.raises(ValueError, match="no shape"):
        reward_shares({"calm": policy}, data, evaluation_shapes(60), contents=("helix",))


def test_a_missing_bound_is_skipped_with_the_reason():
    policy = load_policy(WEIGHTS / "calm.pt")
    lacking = reward_shares({"calm": policy}, {}, evaluation_shapes(60), module_name="policies.npst3.losses")
    assert lacking == "policies.npst3.losses has no reward_upper_bound, EpisodeLosses, episode_return"
    absent = reward_shares({"calm": policy}, {}, evaluation_shapes(60), module_name="policies.npst3.no_such_module")
    assert "cannot be imported" in absent and format_reward_shares(absent).endswith(absent)
    assert "skipped" in format_reward_shares(absent)
