import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.losses import (cut_and_pad, gram, kinematic_loss, kinematic_target, log_kinematics, position_loss,
                                   reward, step_losses, velocity_loss)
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
    assert set(differ.as_floats(0)) == {"content", "style", "p", "ep", "v", "kinematic"}
    with_kinematic = RewardWeights(kinematic=2.0)
    torch.testing.assert_close(reward(differ, with_kinematic), expected - 2.0 * differ.kinematic)


def test_log_kinematics_of_a_known_motion():
    t = torch.arange(6, dtype=torch.float32)
    line = torch.stack([4.0 * t, 0 * t, 0 * t], dim=1)[None]  # 4 mm per step, no acceleration
    k = log_kinematics(line)
    torch.testing.assert_close(k[0, 0], torch.log1p(torch.full((5,), 4.0)))
    assert torch.isnan(k[0, 1, 0]) and torch.isnan(k[0, 2, :2]).all()
    torch.testing.assert_close(k[0, 1, 1:], torch.zeros(4))
    speed = float(torch.log1p(torch.tensor(4.0)))
    torch.testing.assert_close(kinematic_target(line), torch.tensor([[[speed, 0.0], [0.0, 0.0], [0.0, 0.0]]]))


def test_kinematic_loss_looks_at_the_newest_sample_only():
    t = torch.arange(50, dtype=torch.float32)
    line = torch.stack([4.0 * t, 0 * t, 0 * t], dim=1)[None]
    target = kinematic_target(line)
    assert float(kinematic_loss(line, 10, target)[0]) < 1e-10
    shaken = line.clone()
    shaken[0, 9, 1] += 6.0
    assert float(kinematic_loss(shaken, 10, target)[0]) > 1.0
    assert float(kinematic_loss(shaken, 9, target)[0]) < 1e-10  # the shake is not in G's first 9 samples
    assert float(kinematic_loss(shaken, 2, target)[0]) < 1e-10  # only the speed exists after two samples


def test_kinematic_span_asks_for_the_demonstrations_variation_of_speed():
    t = torch.arange(50, dtype=torch.float32)
    alternating = torch.stack([torch.cumsum(torch.where(t % 2 == 0, 2.0, 8.0), 0), 0 * t, 0 * t], dim=1)[None]
    steady = torch.stack([5.0 * t, 0 * t, 0 * t], dim=1)[None]
    target = kinematic_target(alternating, span=10)
    assert target.shape == (10, 3, 2)
    assert float(target[0, 0, 1]) == 0.0 and float(target[9, 0, 1]) > 0.3  # one sample has no spread
    assert float(kinematic_loss(alternating, 30, target)[0]) < 1e-6
    # the steady motion lacks the speed's spread (0.55 in log scale): only a span of samples sees that
    extra = float(kinematic_loss(steady, 30, target)[0] - kinematic_loss(steady, 30, target[:1])[0])
    assert abs(extra - float(target[9, 0, 1]) ** 2) < 0.05
    assert float(kinematic_loss(steady, 3, target)[0]) > 0.0  # a short G is compared with short demonstration runs
