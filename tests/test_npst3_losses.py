import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.losses import cut_and_pad, gram, position_loss, reward, step_losses, velocity_loss
from policies.npst3.presets import RewardWeights


def _trajectories():
    torch.manual_seed(0)
    return (torch.cumsum(torch.randn(2, 50, 3) * 5, dim=1) for _ in range(3))


def test_cut_and_pad_and_gram():
    x = torch.ones(1, 50, 3)
    assert cut_and_pad(x, 7).sum() == 21
    f = torch.randn(2, 8, 25)
    g = gram(f)
    assert g.shape == (2, 8, 8)
    torch.testing.assert_close(g, g.transpose(1, 2))


def test_point_losses_are_in_rt_units():
    a, b = torch.zeros(1, 3), torch.tensor([[300.0, 0.0, 0.0]])
    torch.testing.assert_close(position_loss(a, b, 300.0), torch.tensor([1.0 / 3.0]))
    torch.testing.assert_close(velocity_loss(torch.tensor([[0.0, 30.0, 0]]), torch.tensor([[0.0, 0, 0]]), 300.0),
                               torch.tensor([0.01]))


def test_step_losses_and_reward():
    net = Autoencoder(channels=16).eval()
    content, style, generated = _trajectories()
    same = step_losses(net, content, style, content.clone(), length=10, final=False)
    assert float(same.content.max()) == 0.0 and float(same.p.max()) == 0.0 and float(same.ep.max()) == 0.0
    differ = step_losses(net, content, style, generated, length=50, final=True)
    assert (differ.content > 0).all() and (differ.ep == differ.p).all() and (differ.style > 0).all()
    # samples beyond G's length do not matter
    later = content.clone()
    later[:, 10:] += 1000.0
    torch.testing.assert_close(step_losses(net, later, style, generated, 10, False).content,
                               step_losses(net, content, style, generated, 10, False).content)
    weights = RewardWeights()
    expected = -(100 * differ.content + differ.style + 0.1 * differ.p + differ.ep + 20 * differ.v)
    torch.testing.assert_close(reward(differ, weights), expected)
    assert set(differ.as_floats(0)) == {"content", "style", "p", "ep", "v"}
