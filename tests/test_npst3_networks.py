import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.networks import Actor, Critic
from policies.npst3.presets import CPU, THESIS


def test_thesis_architecture():
    actor, critic = Actor(THESIS), Critic(THESIS)
    convs = [m for m in actor.content_encoder.modules() if isinstance(m, torch.nn.Conv1d)]
    assert [(c.out_channels, c.kernel_size[0]) for c in convs] == [(256, 5), (128, 5), (128, 5)]
    linears = [m for m in actor.hidden.modules() if isinstance(m, torch.nn.Linear)]
    assert [l.out_features for l in linears] == [512, 512, 400, 300]
    assert sum(isinstance(m, torch.nn.BatchNorm1d) for m in actor.modules()) == 4
    assert critic.first[0].out_features == 512 and critic.hidden[0][0].in_features == 512 + 3
    assert critic.extra[0].out_features == 512 and critic.output.out_features == 1
    assert actor.output.weight.abs().max() <= 3e-3 and critic.output.bias.abs().max() <= 3e-3


def test_output_bounds_and_shapes():
    for preset in (CPU, THESIS):
        actor, critic = Actor(preset).eval(), Critic(preset).eval()
        for m in actor.output.parameters():
            torch.nn.init.constant_(m, 10.0)  # saturate
        c, g = torch.randn(3, 50, 3) * 100, torch.randn(3, 50, 3) * 100
        action = actor(c, g)
        assert action.shape == (3, 3)
        assert action.abs().max() <= 0.1 * 300.0 + 1e-4
        assert critic(c, g, action).shape == (3,)
