"""DQN training: checkpointed and resumable to the same weights; the policy file round-trips."""

import numpy as np
import torch

from policies.npst.dqn import checkpoint_path, epsilon, load_or_train, load_policy, policy_path, train_policy
from policies.npst.presets import get_preset
from tests.npst_helpers import one_torch_thread  # noqa: F401 - autouse fixture

TINY = dict(exploration_epochs=2, training_epochs=4, replay=300, checkpoint_every=2, batch_size=8)


def _tiny(task="catch"):
    return get_preset("quick", task).replace(**TINY)


def test_resume_gives_the_same_weights_as_one_run(tmp_path):
    preset = _tiny()
    straight = train_policy(preset, "nervous", 3, tmp_path / "a", resume=False, progress=False)
    partial = train_policy(preset, "nervous", 3, tmp_path / "b", resume=False, progress=False, epochs=3)
    assert not partial.metadata["complete"] and checkpoint_path(tmp_path / "b", preset, "nervous", 3).is_file()
    assert not policy_path(tmp_path / "b", preset, "nervous", 3).exists()
    resumed = train_policy(preset, "nervous", 3, tmp_path / "b", resume=True, progress=False)
    assert resumed.metadata["complete"] and resumed.metadata["updates"] == straight.metadata["updates"] > 0
    for a, b in zip(straight.net.state_dict().values(), resumed.net.state_dict().values()):
        assert torch.equal(a, b)


def test_policy_file_round_trip_and_load_or_train(tmp_path):
    preset = _tiny("grid")
    trained = load_or_train(preset, "fall", 0, tmp_path, progress=False)
    loaded = load_policy(policy_path(tmp_path, preset, "fall", 0))
    assert loaded.preset == preset and loaded.policy == "fall" and loaded.task == "grid"
    assert np.array_equal(loaded.reward, trained.reward)
    x = torch.rand(2, preset.frames, 16, 16)
    assert torch.equal(loaded.net(x), trained.net(x))
    assert load_or_train(preset, "fall", 0, tmp_path, progress=False).metadata == loaded.metadata


def test_epsilon_schedule():
    preset = get_preset("thesis", "catch")
    assert epsilon(preset, 0) == 1.0 and epsilon(preset, 99) == 1.0  # exploration epochs: random actions
    assert epsilon(preset, 100) == 0.1
    assert abs(epsilon(preset, 1099) - 1e-5) < 1e-12


def test_the_grid_styles_rewards_are_scaled_and_contents_is_not(tmp_path):
    preset = _tiny("grid")
    assert preset.style_reward_scale == 0.1
    content = train_policy(preset, "content", 0, tmp_path, resume=False, progress=False, epochs=1)
    fall = train_policy(preset, "fall", 0, tmp_path, resume=False, progress=False, epochs=1)
    unscaled = train_policy(preset.replace(style_reward_scale=1.0), "fall", 0, tmp_path / "u", resume=False,
                            progress=False, epochs=1)
    assert content.reward.max() == 1.0 and unscaled.reward.max() == 1.0
    assert np.allclose(fall.reward, 0.1 * unscaled.reward)
