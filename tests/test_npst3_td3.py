import dataclasses

import numpy as np
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.presets import CPU
from policies.npst3.td3 import TD3, soft_update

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
