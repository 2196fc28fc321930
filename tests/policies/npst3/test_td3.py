import dataclasses

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.presets import CPU, THESIS
from policies.npst3.td3 import TD3, gradients_off, soft_update

TINY = dataclasses.replace(CPU, conv_channels=(4, 4, 4), actor_hidden=(16, 16), critic_extra_hidden=16,
                           batch_size=8)


def _batch(n=8):
    g = torch.Generator().manual_seed(0)
    b = {k: torch.randn(n, 50, 3, generator=g) * 50 for k in ("content", "generated", "next_content", "next_generated")}
    b.update(action=torch.randn(n, 3, generator=g), reward=-torch.rand(n, generator=g), done=torch.zeros(n))
    return b


def test_targets_stay_in_eval_mode_and_get_batch_norm_statistics():
    torch.manual_seed(0)
    agent = TD3(TINY, "cpu")
    for _ in range(4):
        agent.update(_batch())
    for target in (agent.actor_target, agent.qf1_target, agent.qf2_target):
        assert not target.training
        assert not any(p.requires_grad for p in target.parameters())
    bn, target_bn = agent.actor.hidden[0][1], agent.actor_target.hidden[0][1]
    torch.testing.assert_close(target_bn.running_mean, bn.running_mean)
    assert target_bn.running_mean.abs().sum() > 0
    # parameters move by Polyak averaging only, so the target lags the online actor
    assert not torch.equal(agent.actor.output.weight, agent.actor_target.output.weight)


def test_soft_update_math():
    a, b = torch.nn.Linear(2, 2), torch.nn.Linear(2, 2)
    before = a.weight.detach().clone()
    soft_update(a, b, 0.25)
    torch.testing.assert_close(a.weight, 0.75 * before + 0.25 * b.weight)


def test_updates_change_networks_and_act_is_bounded():
    torch.manual_seed(0)
    agent = TD3(TINY, "cpu")
    before = agent.actor.output.weight.detach().clone()
    stats = [agent.update(_batch()) for _ in range(2)]
    assert "actor_loss" in stats[1] and "actor_loss" not in stats[0]  # policy delay 2
    assert not torch.equal(before, agent.actor.output.weight)
    action = agent.act(np.zeros((50, 3)), np.zeros((50, 3)), noise_rng=np.random.default_rng(0))
    assert action.shape == (3,) and np.abs(action).max() <= 30.0
    restored = TD3(TINY, "cpu")
    restored.load_state_dict(agent.state_dict())
    torch.testing.assert_close(restored.actor.output.weight, agent.actor.output.weight)
    assert restored.updates == agent.updates


def test_saturation_penalty_pulls_a_saturated_actor_off_its_bounds():
    def saturation_after_updates(penalty: float) -> float:
        torch.manual_seed(0)
        agent = TD3(dataclasses.replace(TINY, actor_saturation_penalty=penalty, actor_lr=1e-2), "cpu")
        with torch.no_grad():
            agent.actor.output.bias.fill_(5.0)  # tanh(5): at the bound
        for _ in range(100):
            agent.update(_batch())
        agent.actor.eval()
        with torch.no_grad():
            batch = _batch()
            return float(agent.actor.pre_tanh(batch["content"], batch["generated"]).abs().mean())

    assert saturation_after_updates(10.0) < 0.5 * saturation_after_updates(0.0)


TINY_THESIS = dataclasses.replace(THESIS, conv_channels=(4, 4, 4), actor_hidden=(16, 16, 8, 8), critic_extra_hidden=16,
                                  batch_size=8)


def test_inference_batch_norm_keeps_its_initial_statistics():
    torch.manual_seed(0)
    agent = TD3(TINY_THESIS, "cpu")
    for _ in range(4):
        agent.update(_batch())
    norms = [m for net in (agent.actor, agent.qf1, agent.qf2, agent.actor_target) for m in net.modules()
             if isinstance(m, torch.nn.BatchNorm1d)]
    # actor: 6 convolutions + 4 dense layers; critic: 6 + state, action and 3 merged dense layers
    assert len(norms) == 10 + 11 + 11 + 10 and all(m.eps == 1e-3 for m in norms)
    for m in norms:
        torch.testing.assert_close(m.running_mean, torch.zeros_like(m.running_mean))
        torch.testing.assert_close(m.running_var, torch.ones_like(m.running_var))
    assert not agent.actor.training and not agent.qf1.training


def test_the_actor_maximises_the_mean_of_both_critics():
    preset = dataclasses.replace(TINY_THESIS, policy_delay=1, actor_lr=0.0, critic_lr=0.0)
    torch.manual_seed(0)
    agent = TD3(preset, "cpu")
    batch = _batch()
    stats = agent.update(batch)
    with torch.no_grad():  # learning rates 0 and inference batch norm: the networks are as they were
        action = agent.actor(batch["content"], batch["generated"])
        q1 = agent.qf1(batch["content"], batch["generated"], action)
        q2 = agent.qf2(batch["content"], batch["generated"], action)
    assert stats["actor_loss"] == pytest.approx(float(-(0.5 * (q1 + q2)).mean()), rel=1e-5)
    assert stats["actor_loss"] != pytest.approx(float(-q1.mean()), rel=1e-3)


def test_the_actor_step_takes_the_same_gradient_without_the_critics_weight_gradients():
    preset = dataclasses.replace(TINY_THESIS, policy_delay=1, actor_lr=0.0, critic_lr=0.0)
    torch.manual_seed(0)
    agent = TD3(preset, "cpu")
    batch = _batch()
    for network in (agent.actor, agent.qf1, agent.qf2):
        network.eval()  # inference batch norm, as the update runs them
    action = torch.tanh(agent.actor.pre_tanh(batch["content"], batch["generated"])) * agent.max_action
    q = 0.5 * (agent.qf1(batch["content"], batch["generated"], action)
               + agent.qf2(batch["content"], batch["generated"], action))
    reference = torch.autograd.grad(-q.mean(), list(agent.actor.parameters()))  # through critics that want gradients
    agent.update(batch)
    for parameter, expected in zip(agent.actor.parameters(), reference):
        torch.testing.assert_close(parameter.grad, expected)
    assert all(p.requires_grad for network in (agent.qf1, agent.qf2) for p in network.parameters())


def test_gradients_off_restores_the_weights_even_when_the_block_fails():
    network = torch.nn.Linear(2, 2)
    network.bias.requires_grad_(False)  # already off: stays off
    with pytest.raises(RuntimeError):
        with gradients_off(network):
            assert not network.weight.requires_grad
            raise RuntimeError("inside")
    assert network.weight.requires_grad and not network.bias.requires_grad


@pytest.mark.parametrize("every_step", [True, False])
def test_targets_follow_every_critic_update_or_the_actor(every_step):
    torch.manual_seed(0)
    agent = TD3(dataclasses.replace(TINY, target_update_every_step=every_step), "cpu")
    before = agent.qf1_target.output.weight.detach().clone()
    agent.update(_batch())  # policy delay 2: no actor update yet
    assert torch.equal(before, agent.qf1_target.output.weight) is not every_step


def test_exploration_noise_is_clipped():
    torch.manual_seed(0)
    agent = TD3(dataclasses.replace(TINY, action_noise_clip=0.01), "cpu")
    obs = np.zeros((50, 3)), np.zeros((50, 3))
    clean = agent.act(*obs)
    noisy = np.stack([agent.act(*obs, noise_rng=np.random.default_rng(i), noise_std_mm=100.0) for i in range(20)])
    assert np.abs(noisy - clean).max() <= 3.0 + 1e-9 and np.abs(noisy - clean).max() > 2.9


def test_adam_epsilon_from_the_preset():
    assert TD3(TINY_THESIS, "cpu").actor_optimizer.param_groups[0]["eps"] == 1e-7
    assert TD3(TINY, "cpu").q_optimizer.param_groups[0]["eps"] == 1e-8
