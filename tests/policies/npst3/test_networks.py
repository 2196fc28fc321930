import dataclasses

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.networks import Actor, Critic
from policies.npst3.online import inference_copy
from policies.npst3.presets import CPU, THESIS


def test_thesis_architecture():
    actor, critic = Actor(THESIS), Critic(THESIS)
    convs = [m for m in actor.content_encoder.modules() if isinstance(m, torch.nn.Conv1d)]
    assert [(c.out_channels, c.kernel_size[0]) for c in convs] == [(256, 5), (128, 5), (128, 5)]
    linears = [m for m in actor.hidden.modules() if isinstance(m, torch.nn.Linear)]
    assert [l.out_features for l in linears] == [512, 512, 400, 300]
    # the original code: batch norm after each of the 3 + 3 'same' convolutions and the 4 dense layers
    assert sum(isinstance(m, torch.nn.BatchNorm1d) for m in actor.modules()) == 10
    assert all(c.padding == "same" for c in convs) and actor.content_encoder.out_features == 128 * 50
    # the critic: the action through its own Dense 512 + BN, concatenated; the extra 512 before the 400
    assert critic.first[0].out_features == 512 and critic.action_dense[0].in_features == 3
    assert isinstance(critic.action_dense[1], torch.nn.BatchNorm1d) and critic.action_dense[0].out_features == 512
    assert [l.out_features for l in critic.hidden.modules() if isinstance(l, torch.nn.Linear)] == [512, 400, 300]
    assert critic.hidden[0][0].in_features == 1024 and critic.output.in_features == 300
    assert actor.output.weight.abs().max() <= 3e-3 and critic.output.bias.abs().max() <= 3e-3
    assert actor.hidden[0][1].eps == 1e-3  # Keras' batch-norm epsilon
    # Keras' default initialisation: Glorot-uniform weights, zero biases (the outputs stay small-uniform)
    first = actor.hidden[0][0]
    assert not first.bias.any() and first.weight.abs().max() <= (6 / (first.in_features + 512)) ** 0.5
    assert not convs[0].bias.any() and critic.output.bias.abs().max() > 0


def test_cpu_architecture_is_unchanged():
    actor, critic = Actor(CPU), Critic(CPU)
    assert not any(isinstance(m, torch.nn.BatchNorm1d) for m in actor.content_encoder.modules())
    assert critic.first[0].out_features == 128 and critic.hidden[0][0].in_features == 128 + 3
    assert critic.extra[0].out_features == 128 and actor.hidden[0][1].eps == 1e-5
    assert actor.hidden[0][0].bias.abs().max() > 0  # torch's initialisation


def test_thesis_inputs_are_millimetres():
    from policies.npst3.networks import InputFeatures

    x = torch.randn(2, 50, 3) * 100
    content_in, _ = InputFeatures(THESIS)(x, x)
    torch.testing.assert_close(content_in, x)
    content_in, _ = InputFeatures(dataclasses.replace(THESIS, inputs_in_mm=False))(x, x)
    torch.testing.assert_close(content_in, x / 300.0)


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


def test_kinematic_input_features_line_up_generated_with_content():
    from policies.npst3.networks import InputFeatures
    from policies.npst3.trajectories import pad

    content = np.cumsum(np.full((6, 3), 2.0), axis=0) - 2.0  # C[0] = 0, 2 mm per step; one sample ahead of G
    generated = content[:5] + np.array([3.0, 0.0, -3.0])
    features = InputFeatures(CPU)
    assert (features.content_channels, features.generated_channels) == (6, 9)
    as_batch = lambda x: torch.as_tensor(pad(x, 50, "right"), dtype=torch.float32)[None]
    content_in, generated_in = features(as_batch(content), as_batch(generated))
    unit = CPU.action_scale * CPU.robot_threshold_mm
    torch.testing.assert_close(generated_in[0, -5:, 6:], torch.tensor([[3.0, 0.0, -3.0]] * 5) / unit)
    torch.testing.assert_close(generated_in[0, :-5, 6:], torch.zeros(45, 3))
    torch.testing.assert_close(content_in[0, -1, 3:], torch.full((3,), 2.0) / unit)  # the content's last step
    torch.testing.assert_close(content_in[0, -1, :3], torch.full((3,), 10.0) / CPU.robot_threshold_mm)


def test_an_actor_that_does_not_read_generated_answers_the_same_whatever_g_did():
    torch.manual_seed(0)
    content, generated = torch.randn(2, 50, 3) * 10, torch.randn(2, 50, 3) * 10
    other = generated + torch.randn(2, 50, 3) * 5
    sighted = Actor(CPU).eval()
    blind = Actor(dataclasses.replace(CPU, actor_reads_generated=False)).eval()
    blind.load_state_dict(sighted.state_dict())
    with torch.no_grad():
        assert not torch.allclose(sighted(content, generated), sighted(content, other))
        assert torch.equal(blind(content, generated), blind(content, other))
        assert not torch.allclose(blind(content, generated), blind(content * 2, generated))
        traced = inference_copy(blind, 50)  # the daemon's copy is blind too
        torch.testing.assert_close(traced(content[:1], other[:1]), blind(content[:1], generated[:1]))


def test_an_actor_that_reads_the_newest_samples_of_g_ignores_its_older_motion_only():
    torch.manual_seed(0)
    content, generated = torch.randn(2, 50, 3) * 10, torch.randn(2, 50, 3) * 10
    older = generated.clone()
    older[:, :-3] += torch.randn(2, 47, 3) * 5  # the newest three samples and the velocity into them kept
    newest = generated.clone()
    newest[:, -1] += 5.0
    sighted = Actor(CPU).eval()
    recent = Actor(dataclasses.replace(CPU, actor_generated_recent=2)).eval()
    recent.load_state_dict(sighted.state_dict())  # the mask is not a weight: shipped files still load
    with torch.no_grad():
        assert not torch.allclose(sighted(content, generated), sighted(content, older))
        assert torch.equal(recent(content, generated), recent(content, older))
        assert not torch.allclose(recent(content, generated), recent(content, newest))
        traced = inference_copy(recent, 50)
        torch.testing.assert_close(traced(content[:1], older[:1]), recent(content[:1], generated[:1]))
    for bad in ({"actor_generated_recent": -1}, {"actor_generated_recent": 51},
                {"actor_generated_recent": 2, "actor_reads_generated": False}):
        with pytest.raises(ValueError, match="actor_generated_recent"):
            dataclasses.replace(CPU, **bad)


def test_an_actor_that_does_not_read_g_s_velocity_reads_where_g_stands_only():
    torch.manual_seed(0)
    content, generated = torch.randn(2, 50, 3) * 10, torch.randn(2, 50, 3) * 10
    moved_before = generated.clone()
    moved_before[:, -2] += 7.0  # the newest sample kept, the velocity into it changed
    newest = generated.clone()
    newest[:, -1] += 5.0
    preset = dataclasses.replace(CPU, actor_generated_recent=1, actor_reads_generated_velocity=False)
    sighted = Actor(dataclasses.replace(CPU, actor_generated_recent=1)).eval()
    offset_only = Actor(preset).eval()
    offset_only.load_state_dict(sighted.state_dict())
    with torch.no_grad():
        assert not torch.allclose(sighted(content, generated), sighted(content, moved_before))
        assert torch.equal(offset_only(content, generated), offset_only(content, moved_before))
        assert not torch.allclose(offset_only(content, generated), offset_only(content, newest))
    for bad in ({"input_features": "positions"}, {"actor_reads_generated": False, "actor_generated_recent": 0}):
        with pytest.raises(ValueError, match="actor_reads_generated_velocity"):
            dataclasses.replace(CPU, actor_reads_generated_velocity=False, **bad)
