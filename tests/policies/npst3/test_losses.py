import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.losses import (
    LossForm,
    cut_and_pad,
    gram,
    kinematic_loss,
    kinematic_target,
    log_kinematics,
    position_loss,
    reward,
    speed_quantile_loss,
    step_losses,
    velocity_loss,
)
from policies.npst3.presets import THESIS, RewardWeights
from tests.npst3_reference import thesis_reward, thesis_step_losses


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


def _path(steps: torch.Tensor) -> torch.Tensor:
    return torch.cat([torch.zeros(steps.shape[0], 1, 3), steps.cumsum(dim=1)], dim=1)


def test_the_speed_quantile_loss_compares_speed_distributions_not_their_order():
    torch.manual_seed(1)
    steps = torch.randn(1, 49, 3) * 5
    style = _path(steps)
    shuffled = _path(steps[:, torch.randperm(49)])
    turned = _path(steps @ torch.linalg.qr(torch.randn(3, 3))[0])  # the same speeds in other directions
    assert float(speed_quantile_loss(shuffled, style, 50, 300.0)) == pytest.approx(0.0, abs=1e-10)
    assert float(speed_quantile_loss(turned, style, 50, 300.0)) == pytest.approx(0.0, abs=1e-10)
    # the per-step form asks each step for the style's speed at that index, so reordering costs there
    per_step = velocity_loss(shuffled[0, 1:] - shuffled[0, :-1], style[0, 1:] - style[0, :-1], 300.0)
    assert float(per_step.mean()) > 1e-5
    # a steady motion at the style's mean speed costs, its speed spread missing
    speeds = steps.norm(dim=2)
    steady = _path(torch.nn.functional.normalize(steps, dim=2) * speeds.mean())
    expected = float(((speeds.sort(dim=1).values - speeds.mean()) / 300.0).pow(2).mean())
    assert float(speed_quantile_loss(steady, style, 50, 300.0)) == pytest.approx(expected, rel=1e-4)
    # only the first `length` samples count, as for the other losses
    later = style.clone()
    later[:, 10:] += torch.randn(1, 40, 3) * 100
    torch.testing.assert_close(speed_quantile_loss(later, style, torch.tensor([10]), 300.0),
                               speed_quantile_loss(style, style, torch.tensor([10]), 300.0))
    assert float(speed_quantile_loss(later, style, 11, 300.0)) > 0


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


# --- conformance with the original formulas (tests/npst3_reference.py, numpy by hand)

def _fixed_windows():
    """Three fixed, small 50-sample windows in mm (content, style, generated): no random draws."""
    t = np.arange(50, dtype=np.float64)[:, None]
    content = np.hstack([3.0 * t, 1.5 * t, 0.0 * t])
    style = np.hstack([20.0 * np.sin(t / 4.0), 6.0 * t ** 0.5, 15.0 * np.cos(t / 7.0) - 15.0])
    generated = content + np.hstack([8.0 * np.sin(t / 3.0), -4.0 * np.sin(t / 5.0), 5.0 * (1 - np.cos(t / 6.0))])
    return content, style, generated


def _small_network():
    net = Autoencoder(channels=6, kernel=5).eval()
    with torch.no_grad():  # fixed weights, so the figures do not depend on torch's initialisation
        grid = torch.arange(net.encoder_conv.weight.numel(), dtype=torch.float32)
        net.encoder_conv.weight.copy_((torch.sin(grid * 0.7) * 0.05).reshape(net.encoder_conv.weight.shape))
        net.encoder_conv.bias.copy_(torch.linspace(-0.2, 0.2, 6))
    kernel = net.encoder_conv.weight.detach().numpy().transpose(2, 1, 0).astype(np.float64)
    return net, kernel, net.encoder_conv.bias.detach().numpy().astype(np.float64)


@pytest.mark.parametrize(("n", "final"), [(2, False), (7, False), (31, False), (50, True)])
def test_thesis_terms_match_the_original_formulas_by_hand(n, final):
    net, kernel, bias = _small_network()
    content, style, generated = _fixed_windows()
    expected = thesis_step_losses(content, style, generated, n, final, kernel, bias)
    batch = lambda x: torch.as_tensor(x, dtype=torch.float32)[None]
    got = step_losses(net, batch(content), batch(style), batch(generated), n, final, form=LossForm.of(THESIS))
    for name, value in expected.items():
        assert float(getattr(got, name)[0]) == pytest.approx(value, rel=1e-4, abs=1e-12), name
    assert float(reward(got, THESIS.reward)[0]) == pytest.approx(thesis_reward(expected), rel=1e-4)


def test_the_cpu_form_differs_from_the_original_where_it_says():
    net, kernel, bias = _small_network()
    content, style, generated = _fixed_windows()
    batch = lambda x: torch.as_tensor(x, dtype=torch.float32)[None]
    cpu = step_losses(net, batch(content), batch(style), batch(generated), 31, False)  # the default form: cpu's
    expected = thesis_step_losses(content, style, generated, 31, False, kernel, bias)
    assert float(cpu.content[0]) == pytest.approx(expected["content"], rel=1e-4)  # the same content term
    assert float(cpu.style[0]) != pytest.approx(expected["style"], rel=1e-2)  # channels x channels Gram
    dg, ds = generated[30] - generated[29], style[30] - style[29]
    assert float(cpu.v[0]) == pytest.approx(((np.linalg.norm(dg) - np.linalg.norm(ds)) / 300.0) ** 2, rel=1e-4)
    f = torch.randn(2, 6, 25)
    assert gram(f, "time").shape == (2, 25, 25) and gram(f).shape == (2, 6, 6)
    with pytest.raises(ValueError, match="gram orientation"):
        gram(f, "diagonal")
