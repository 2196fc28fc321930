"""Direct optimisation of G against a preset's reward: the same return as the environment's, and an upper bound."""

import argparse
import dataclasses

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from clients.commands import optimize
from policies.npst3.autoencoder import Autoencoder, save_autoencoder
from policies.npst3.direct_optimization import (
    EpisodeLosses,
    episode_return,
    extent_mm,
    load_test_trajectories,
    optimize_generated,
    reward_upper_bound,
    speed_distance,
)
from policies.npst3.environment import StyleEpisode
from policies.npst3.losses import kinematic_target
from policies.npst3.presets import CPU, THESIS
from policies.npst3.style_data import procedural_style_data


def _network():
    torch.manual_seed(0)
    return Autoencoder(channels=8).eval()


def _play(preset, network, windows, seed=0):
    """One environment episode with small random actions: (content, style, generated, return)."""
    env = StyleEpisode(preset, network, windows, seed=seed)
    env.reset()
    rng, total, done = np.random.default_rng(seed), 0.0, False
    while not done:
        _, reward, done, _ = env.step(rng.normal(scale=2.0, size=3))
        total += reward
    return env.content, env.style, env.generated, total


@pytest.mark.parametrize("preset", [THESIS, CPU, dataclasses.replace(CPU, kinematic_span=10)],
                         ids=["thesis", "cpu", "cpu-span10"])
def test_the_return_is_the_environments(preset):
    network, windows = _network(), procedural_style_data("happy", preset).windows[:4]
    content, style, generated, total = _play(preset, network, windows)
    reference = kinematic_target(torch.as_tensor(windows, dtype=torch.float32), preset.kinematic_span)
    losses = EpisodeLosses(network, torch.as_tensor(content, dtype=torch.float32),
                           torch.as_tensor(style, dtype=torch.float32), preset, reference)
    with torch.no_grad():
        got = float(episode_return(losses(torch.as_tensor(generated, dtype=torch.float32)), preset.reward))
    assert got == pytest.approx(total, rel=1e-4)


def test_the_optimum_bounds_a_policy_and_the_caller_network_is_untouched():
    network, windows = _network(), procedural_style_data("angry", THESIS).windows[:1]
    content, style, _, played = _play(THESIS, network, windows, seed=1)
    before = [p.detach().clone() for p in network.parameters()]
    result = optimize_generated(network, content, style, THESIS, iterations=15)
    assert result.return_after > result.return_before and result.return_after > played
    assert result.losses_before["p"] == pytest.approx(0.0, abs=1e-9)  # it starts on the content
    assert result.losses_after["v"] < result.losses_before["v"]  # and moves towards the style's speeds
    np.testing.assert_array_equal(result.generated[0], content[0])  # G[0] is given
    assert all(torch.equal(a, b) and b.requires_grad and b.grad is None for a, b in zip(before, network.parameters()))
    bound = reward_upper_bound(network, content, style, THESIS, iterations=15)
    assert bound == pytest.approx(result.return_after, rel=1e-6)
    adam = optimize_generated(network, content, style, THESIS, method="adam", iterations=10, learning_rate=1e-3)
    assert adam.return_after > adam.return_before and adam.evaluations == 10


def test_bad_arguments_are_refused():
    network, style = _network(), np.zeros((50, 3))
    with pytest.raises(ValueError, match="method"):
        optimize_generated(network, np.zeros((50, 3)), style, THESIS, method="sgd")
    with pytest.raises(ValueError, match="style window"):
        optimize_generated(network, np.zeros((50, 3)), np.zeros((40, 3)), THESIS)
    with pytest.raises(ValueError, match="iterations"):
        optimize_generated(network, np.zeros((50, 3)), style, THESIS, iterations=0)


def test_test_trajectories_share_one_scale(tmp_path):
    t = np.linspace(0.0, 1.0, 50)[:, None]
    for name, shape in (("line", np.hstack([t, t, t])), ("sine", np.hstack([t, t, np.sin(6 * t)])),
                        ("square", np.hstack([2 * t, 0 * t, -t]))):
        np.savetxt(tmp_path / f"{name}-test.txt", shape + 0.5)
    shapes = load_test_trajectories(tmp_path, 300.0)
    assert max(float(np.abs(s).max()) for s in shapes.values()) == pytest.approx(300.0)
    assert float(np.abs(shapes["square"][:, 0]).max()) == pytest.approx(300.0)  # the largest of all: 2 -> RT
    assert float(np.abs(shapes["line"]).max()) == pytest.approx(150.0) and not shapes["line"][0].any()
    (tmp_path / "sine-test.txt").write_text("1 2\n3 4\n")
    with pytest.raises(ValueError, match="sine-test.txt"):
        load_test_trajectories(tmp_path)
    with pytest.raises(FileNotFoundError, match="no such"):
        load_test_trajectories(tmp_path / "absent")


def test_speed_and_size_figures():
    t = np.arange(50, dtype=np.float64)[:, None]
    slow, fast = np.hstack([2 * t, 0 * t, 0 * t]), np.hstack([5 * t, 0 * t, 0 * t])
    assert speed_distance(slow[None], fast[None]) == pytest.approx(3.0)
    assert extent_mm(fast) == pytest.approx(2.5 * extent_mm(slow))


def test_the_command_prints_every_term_and_records_to_rerun(tmp_path, capsys, caplog):
    save_autoencoder(_network(), tmp_path / "ae.pt")
    parser = argparse.ArgumentParser()
    optimize.register(parser.add_subparsers())
    args = parser.parse_args(["optimize", "--style", "calm", "--content", "line", "circle", "--iterations", "5",
                              "--loss-network", str(tmp_path / "ae.pt"), "--tests", str(tmp_path / "none"),
                              "--record", str(tmp_path / "o.rrd")])
    assert args.handler(args) == 0
    out = capsys.readouterr().out
    assert "calm   line" in out and "calm   circle" in out and "return" in out and "speed W1" in out
    from rerun.chunk import RrdReader
    paths = {str(chunk.entity_path) for chunk in RrdReader(tmp_path / "o.rrd").stream()}
    assert {"/optimize/calm/line/content", "/optimize/calm/line/style", "/optimize/calm/line/generated"} <= paths
    args = parser.parse_args(["optimize", "--style", "calm", "--content", "zigzag", "--loss-network",
                              str(tmp_path / "ae.pt"), "--tests", str(tmp_path / "none")])
    assert args.handler(args) == 2 and "unknown content 'zigzag'" in caplog.text
    args = parser.parse_args(["optimize", "--style", "calm", "--content", "sine-test", "--loss-network",
                              str(tmp_path / "ae.pt"), "--tests", str(tmp_path / "none")])
    assert args.handler(args) == 2 and "test trajectories line, sine, square are not in" in caplog.text


def test_only_the_chosen_terms_are_optimised():
    weights = optimize._weights(dataclasses.replace(THESIS), ["style"])
    assert (weights.style, weights.content, weights.velocity, weights.position, weights.endpoint) == (1.0, 0, 0, 0, 0)
