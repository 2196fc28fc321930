import dataclasses
import json
import os

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.environment import StyleEpisode
from policies.npst3.intent import WindowCodeSchedule
from policies.npst3.losses import kinematic_target
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.policy_file import load_policy
from policies.npst3.presets import BACKPROP, with_overrides
from policies.npst3.style_data import procedural_style_data
from policies.npst3.train import TrainConfig
from policies.npst3.train_backprop import (
    EpisodeBatch,
    demonstration_profiles_of,
    distribution_term,
    episode_returns,
    rollout,
    sample_episodes,
    sliding_observation,
    train_backprop,
)

os.environ["RERUN_ANALYTICS"] = "0"
# short episodes and small networks; a window of 12 samples so that episodes of 20 steps slide
TINY = dataclasses.replace(BACKPROP, conv_channels=(4, 4, 4), conv_kernel=3, actor_hidden=(16, 16), window_steps=12,
                           episode_steps=20, backprop_batch_episodes=3, checkpoint_every_episodes=1,
                           reward=dataclasses.replace(BACKPROP.reward, overflow=5.0))


def _episode_of_environment(environment: StyleEpisode, episodes: EpisodeBatch, index: int) -> None:
    environment.content = episodes.content[index].double().numpy()
    environment.style = episodes.style[index].double().numpy()
    environment.generated = episodes.start[index, None].double().numpy()


@pytest.mark.parametrize("velocity_loss, action_mode, kinematic_reference", [
    ("speed", "squashed_velocity", "pooled"), ("quantiles", "squashed_velocity", "pooled"),
    ("quantiles", "squashed_tempo", "pooled"), ("quantiles", "squashed_velocity", "window")])
def test_the_rollout_and_its_return_are_the_environments(velocity_loss, action_mode, kinematic_reference):
    preset = dataclasses.replace(TINY, velocity_loss=velocity_loss, action_mode=action_mode,
                                 kinematic_reference=kinematic_reference,
                                 reward=dataclasses.replace(TINY.reward, kinematic=1.0))
    torch.manual_seed(0)
    loss_network = Autoencoder(channels=8).eval()
    windows = procedural_style_data("happy", preset).windows[:, :preset.window_steps]
    windows = windows - windows[:, :1]
    actor = Actor(preset).eval()
    if action_mode == "squashed_tempo":  # a tempo that holds back: the overflow and the squash both count
        with torch.no_grad():
            actor.output.bias[3] = -1.5
    episodes = sample_episodes(np.random.default_rng(1), preset, windows, 2)
    reference = kinematic_target(torch.as_tensor(windows, dtype=torch.float32), preset.kinematic_span)
    with torch.no_grad():
        generated, overflow, _ = rollout(actor, preset, episodes)
        returns, _ = episode_returns(loss_network, preset, episodes, generated, overflow, reference)

    environment = StyleEpisode(preset, loss_network, windows, seed=0)
    for index in range(2):
        environment.reset()
        _episode_of_environment(environment, episodes, index)
        total, done = 0.0, False
        while not done:
            observation = environment.observation()
            mine = sliding_observation(episodes.content[index:index + 1],
                                       [generated[index:index + 1, i] for i in range(len(environment.generated))],
                                       preset.window_steps)
            for theirs, ours in zip(observation, mine):
                np.testing.assert_allclose(ours[0].numpy(), theirs, atol=1e-4)
            with torch.no_grad():
                action = actor(*(torch.as_tensor(x, dtype=torch.float32)[None] for x in observation))[0].numpy()
            _, reward, done, _ = environment.step(action.astype(np.float64))
            total += reward
        np.testing.assert_allclose(environment.generated, generated[index].numpy(), atol=1e-3)
        assert float(returns[index]) == pytest.approx(total, rel=1e-4)


@pytest.mark.parametrize("action_mode", ["squashed_velocity", "squashed_tempo"])
def test_gradients_reach_every_actor_weight_through_the_rollout(action_mode):
    """The tempo's output too: its weights get a gradient through G."""
    torch.manual_seed(0)
    preset = dataclasses.replace(TINY, action_mode=action_mode)
    loss_network = Autoencoder(channels=8).eval().requires_grad_(False)
    windows = procedural_style_data("angry", preset).windows[:, :preset.window_steps]
    actor = Actor(preset).eval()
    episodes = sample_episodes(np.random.default_rng(2), preset, windows - windows[:, :1], 2)
    generated, overflow, _ = rollout(actor, preset, episodes)
    returns, _ = episode_returns(loss_network, preset, episodes, generated, overflow,
                                 kinematic_target(torch.as_tensor(windows, dtype=torch.float32), preset.kinematic_span))
    returns.mean().backward()
    assert all(p.grad is not None and float(p.grad.abs().sum()) > 0 for p in actor.parameters())
    assert actor.output.weight.shape[0] == (4 if action_mode == "squashed_tempo" else 3)
    assert float(actor.output.weight.grad[-1].abs().sum()) > 0


def _config(tmp_path, name, **overrides):
    values = dict(style="calm", preset=TINY, seed=3, total_steps=3 * 3 * 20, checkpoint_dir=tmp_path / name / "ck",
                  weights_dir=tmp_path / name / "w", run_dir=tmp_path / name / "runs", progress=False)
    return TrainConfig(**(values | overrides))


def test_training_raises_the_return_and_a_resumed_run_is_the_same_run(tmp_path):
    torch.manual_seed(0)
    loss_network = Autoencoder(channels=8).eval()
    data = procedural_style_data("calm", TINY)
    data = dataclasses.replace(data, windows=data.windows[:, :TINY.window_steps] - data.windows[:, :1])
    straight = train_backprop(_config(tmp_path, "a", snapshot_dir=tmp_path / "snap", snapshot_every=1), data,
                              loss_network)
    assert straight.iterations == 3 and straight.episodes == 9 and straight.steps == 180 and len(straight.returns) == 3
    assert [p.name for p in sorted((tmp_path / "snap").rglob("*.pt"))] == [
        "calm-iteration00001.pt", "calm-iteration00002.pt", "calm-iteration00003.pt"]

    train_backprop(_config(tmp_path, "b", total_steps=2 * 3 * 20), data, loss_network)  # "stopped" after 2
    resumed = train_backprop(_config(tmp_path, "b", resume=True), data, loss_network)
    assert resumed.returns == straight.returns
    for a, b in zip(straight.actor.state_dict().values(), resumed.actor.state_dict().values()):
        torch.testing.assert_close(a, b)
    meta = json.loads(straight.weights_path.with_suffix(".json").read_text())
    assert meta["preset"] == "backprop" and meta["trainer"] == "backprop" and meta["steps"] == 180

    torch.manual_seed(3)  # the trainer's seed: its actor before the first step
    untrained = Actor(TINY).eval()
    trained = train_backprop(_config(tmp_path, "c", total_steps=30 * 3 * 20), data, loss_network).actor
    fixed = sample_episodes(np.random.default_rng(7), TINY, data.windows, 6)
    reference = kinematic_target(torch.as_tensor(data.windows, dtype=torch.float32), TINY.kinematic_span)

    def mean_return(actor):
        with torch.no_grad():
            generated, overflow, _ = rollout(actor, TINY, fixed)
            return float(episode_returns(loss_network, TINY, fixed, generated, overflow, reference)[0].mean())

    assert mean_return(trained) > mean_return(untrained) + 1.0


def test_a_run_with_many_overrides_still_writes_its_checkpoint_and_recording(tmp_path):
    # each override lengthens the preset's name, which names the files: past ~255 bytes the OS refuses them
    overrides = [f"reward.{name}=0" for name in ("style", "position", "endpoint", "velocity", "kinematic")]
    overrides += ["distribution_weight=1", "distribution_every=4", "distribution_slow_tail_weight=200",
                  "distribution_slow_tail_share=0.5", "distribution_slow_tail_levels=3"]
    preset = with_overrides(TINY, overrides * 2)
    assert len(preset.name) > 300
    torch.manual_seed(0)
    data = procedural_style_data("calm", preset)
    data = dataclasses.replace(data, windows=data.windows[:, :preset.window_steps] - data.windows[:, :1])
    config = _config(tmp_path, "long", preset=preset, total_steps=3 * 20)
    train_backprop(config, data, Autoencoder(channels=8).eval())
    assert config.checkpoint_path.is_file() and len(config.checkpoint_path.name) < 200
    assert len(list((tmp_path / "long" / "runs").glob("*.rrd"))) == 1
    other = with_overrides(TINY, overrides * 2 + ["distribution_slow_tail_levels=4"])
    assert _config(tmp_path, "long", preset=other).checkpoint_path != config.checkpoint_path  # never resumes it


def test_backprop_needs_sliding_windows():
    restart = dataclasses.replace(TINY, window_mode="restart", action_mode="velocity")
    windows = procedural_style_data("calm", restart).windows
    with pytest.raises(ValueError, match="sliding"):
        rollout(Actor(restart), restart, sample_episodes(np.random.default_rng(0), restart, windows, 2))


def test_an_intent_actor_is_rolled_out_on_each_episodes_own_intent_and_learns_through_it():
    preset = dataclasses.replace(TINY, intent_channels=2)
    torch.manual_seed(0)
    loss_network = Autoencoder(channels=8).eval().requires_grad_(False)
    windows = procedural_style_data("happy", preset).windows[:, :preset.window_steps]
    windows = windows - windows[:, :1]
    episodes = sample_episodes(np.random.default_rng(1), preset, windows, 2)
    assert episodes.intent is not None and episodes.intent.shape == (2, preset.episode_steps, 2)
    # without an intent the same seed draws the same episodes as before there was one
    plain = sample_episodes(np.random.default_rng(1), TINY, windows, 2)
    assert plain.intent is None and torch.equal(plain.content, episodes.content)

    actor = Actor(preset).eval()
    generated, overflow, _ = rollout(actor, preset, episodes)
    other = dataclasses.replace(episodes, intent=episodes.intent.flip(0))  # the same episodes, swapped intents
    assert not torch.allclose(rollout(actor, preset, other)[0], generated)
    returns, _ = episode_returns(loss_network, preset, episodes, generated, overflow,
                                 kinematic_target(torch.as_tensor(windows, dtype=torch.float32), preset.kinematic_span))
    returns.mean().backward()
    first = actor.hidden[0][0].weight  # the intent's columns come after the windows' features
    assert float(first.grad[:, -2:].abs().sum()) > 0
    with pytest.raises(ValueError, match="intent of 2 channels"):
        actor(*sliding_observation(episodes.content, [episodes.start], preset.window_steps))


def test_the_distribution_term_reaches_the_actor_and_is_logged(tmp_path):
    preset = dataclasses.replace(TINY, distribution_weight=5.0, distribution_every=4)
    torch.manual_seed(0)
    loss_network = Autoencoder(channels=8).eval()
    data = procedural_style_data("angry", preset)
    data = dataclasses.replace(data, windows=data.windows[:, :preset.window_steps] - data.windows[:, :1])
    profiles = demonstration_profiles_of(data.windows, preset)
    assert profiles.short_speeds is None and profiles.autocorrelation is None
    actor = Actor(preset).eval()
    episodes = sample_episodes(np.random.default_rng(2), preset, data.windows, 3)
    term = distribution_term(rollout(actor, preset, episodes)[0], profiles, preset)
    term.backward()
    assert float(term) > 0 and all(p.grad is not None for p in actor.parameters())
    with_term = train_backprop(_config(tmp_path, "d", preset=preset), data, loss_network)
    without = train_backprop(_config(tmp_path, "e"), data, loss_network)
    assert with_term.returns[0] == without.returns[0]  # the same first batch, before the term has acted
    assert with_term.returns[1:] != without.returns[1:]


def _line_at_speeds(speeds: list[float]) -> torch.Tensor:
    """(T, 3) a straight line along x whose steps have these lengths."""
    x = torch.cumsum(torch.tensor([0.0, *speeds]), dim=0)
    return torch.stack([x, torch.zeros_like(x), torch.zeros_like(x)], dim=1)


def test_the_short_windows_tell_bursts_from_a_cycle_with_the_same_speeds():
    # Seconds of 4 steps: bursts (a slow second, then a fast one) against a cycle that alternates slow and
    # fast steps within every second. Every window of 8 steps holds the same sorted speeds in both, so
    # only the short windows can tell them apart.
    preset = dataclasses.replace(TINY, window_steps=9, distribution_weight=1.0, distribution_every=4,
                                 distribution_short_steps=5)
    burst_speeds = ([1.0] * 4 + [5.0] * 4) * 5
    cycle_speeds = [1.0, 5.0] * 20
    demonstration = torch.stack([_line_at_speeds(burst_speeds[k:k + 8]) for k in range(0, 32, 4)])
    profiles = demonstration_profiles_of(demonstration.numpy(), preset)
    assert profiles.short_speeds is not None and profiles.short_speeds.shape[1] == 4
    like = torch.stack([_line_at_speeds(burst_speeds[4:24]), _line_at_speeds(burst_speeds[:20])])
    cycle = torch.stack([_line_at_speeds(cycle_speeds[:20]), _line_at_speeds(cycle_speeds[1:21])])
    long_only = dataclasses.replace(preset, distribution_short_steps=0)
    long_profiles = demonstration_profiles_of(demonstration.numpy(), long_only)
    assert float(distribution_term(cycle, long_profiles, long_only)) == pytest.approx(
        float(distribution_term(like, long_profiles, long_only)), abs=1e-5)
    assert float(distribution_term(cycle, profiles, preset)) > float(distribution_term(like, profiles, preset)) + 0.5
    with pytest.raises(ValueError, match="distribution_short_steps"):
        dataclasses.replace(TINY, distribution_short_steps=5)  # no distribution_weight
    with pytest.raises(ValueError, match="distribution_short_steps"):
        dataclasses.replace(preset, distribution_short_steps=10)  # longer than a window


def test_relative_speeds_ask_for_the_bursts_at_the_operator_pace_whatever_the_pace():
    # The demonstration moves in bursts at 3 mm per step on average; G is asked to do so around a content
    # that moves steadily at 1 mm per step. In millimetres, bursts around that slower pace are still far from
    # the demonstration; relative to the pace they match it, and a steady G does not.
    preset = dataclasses.replace(TINY, window_steps=9, distribution_weight=1.0, distribution_every=4,
                                 distribution_short_steps=5, distribution_relative="both")
    burst_speeds = ([1.5] * 4 + [4.5] * 4) * 5
    demonstration = torch.stack([_line_at_speeds(burst_speeds[k:k + 8]) for k in range(0, 32, 4)])
    profiles = demonstration_profiles_of(demonstration.numpy(), preset)
    content = torch.stack([_line_at_speeds([1.0] * 20)] * 2)
    bursts = torch.stack([_line_at_speeds([s / 3 for s in burst_speeds[4:24]]),
                          _line_at_speeds([s / 3 for s in burst_speeds[:20]])])
    assert float(distribution_term(bursts, profiles, preset, content)) < 1e-3
    assert float(distribution_term(content, profiles, preset, content)) > 0.2
    in_mm = dataclasses.replace(preset, distribution_relative="none")
    assert float(distribution_term(bursts, demonstration_profiles_of(demonstration.numpy(), in_mm), in_mm)) > 1.0
    with pytest.raises(ValueError, match="needs the episodes' content"):
        distribution_term(bursts, profiles, preset)
    # "short": the 5 s windows in millimetres, their short runs relative to the pace, at their own weight
    short_only = dataclasses.replace(preset, distribution_relative="short", distribution_short_weight=7.0)
    long_in_mm = dataclasses.replace(in_mm, distribution_short_steps=0)
    assert float(distribution_term(bursts, demonstration_profiles_of(demonstration.numpy(), short_only), short_only,
                                   content)) == pytest.approx(float(distribution_term(
                                       bursts, demonstration_profiles_of(demonstration.numpy(), long_in_mm),
                                       long_in_mm)), abs=1e-3)
    steady_short = distribution_term(content, demonstration_profiles_of(demonstration.numpy(), short_only),
                                     short_only, content)
    steady_long = distribution_term(content, demonstration_profiles_of(demonstration.numpy(), long_in_mm), long_in_mm)
    assert float(steady_short - steady_long) > 7 * 0.2 * 0.5  # the short runs' relative term, at weight 7


def test_the_pause_term_pays_for_hesitating_while_the_operator_moves_not_for_stopping_with_it():
    preset = dataclasses.replace(TINY, window_steps=9, distribution_every=4, distribution_pause_weight=1.0,
                                 distribution_pause_softness=0.02)
    hesitant = ([3.0] * 3 + [0.0]) * 10  # a quarter of the steps paused, at 3 mm per step otherwise
    demonstration = torch.stack([_line_at_speeds(hesitant[k:k + 8]) for k in range(0, 32, 4)])
    profiles = demonstration_profiles_of(demonstration.numpy(), preset)
    assert profiles.pause_share == pytest.approx(0.25, abs=1e-3)
    content = torch.stack([_line_at_speeds([2.0] * 20)] * 2)
    pausing = torch.stack([_line_at_speeds([s * 2 / 3 for s in hesitant[:20]])] * 2)
    assert float(distribution_term(pausing, profiles, preset, content)) < 1e-4
    assert float(distribution_term(content, profiles, preset, content)) == pytest.approx(0.25 ** 2, abs=1e-3)
    # an operator who stops a quarter of the time, followed exactly: no step counts, so no pause either
    stopping = torch.stack([_line_at_speeds([s * 2 / 3 for s in hesitant[:20]])] * 2)
    assert float(distribution_term(stopping, profiles, preset, stopping)) == pytest.approx(0.25 ** 2, abs=1e-3)
    with pytest.raises(ValueError, match="needs the episodes' content"):
        distribution_term(pausing, profiles, preset)
    with pytest.raises(ValueError, match="distribution_pause_below"):
        dataclasses.replace(preset, distribution_pause_below=1.5)


def test_the_slow_tail_term_pulls_the_slowest_steps_towards_the_takes_hesitations():
    preset = dataclasses.replace(TINY, window_steps=9, distribution_every=4, distribution_slow_tail_weight=1.0,
                                 distribution_slow_tail_share=0.2, distribution_slow_tail_levels=4)
    hesitant = ([3.0] * 3 + [0.0]) * 10  # a quarter of the steps paused
    demonstration = torch.stack([_line_at_speeds(hesitant[k:k + 8]) for k in range(0, 32, 4)])
    profiles = demonstration_profiles_of(demonstration.numpy(), preset)
    assert profiles.slow_tail is not None and float(profiles.slow_tail.abs().max()) < 1e-6
    content = torch.stack([_line_at_speeds([2.0] * 20)] * 2)
    pausing = torch.stack([_line_at_speeds([s * 2 / 3 for s in hesitant[:20]])] * 2)
    assert float(distribution_term(pausing, profiles, preset, content)) < 1e-6
    slowed = torch.stack([_line_at_speeds([2.0, 2.0, 2.0, 1.0] * 5)] * 2).requires_grad_()  # half the pace
    term = distribution_term(slowed, profiles, preset, content)
    assert float(term.detach()) == pytest.approx(0.25, abs=1e-3)  # every slow quantile at 0.5 of the pace against 0
    term.backward()
    assert slowed.grad is not None and float(slowed.grad.abs().sum()) > 0
    with pytest.raises(ValueError, match="distribution_slow_tail_share"):
        dataclasses.replace(preset, distribution_slow_tail_share=0.0)


def _zigzag(count: int, length: int, period: int, rng: np.random.Generator) -> torch.Tensor:
    """(count, length, 3) windows that step +s then -s along one axis, period/2 steps each way: a cycle."""
    half = period // 2
    direction = np.tile(np.r_[np.ones(half), -np.ones(half)], length // period + 2)
    windows = []
    for _ in range(count):
        start = rng.integers(period)
        steps = direction[start:start + length - 1, None] * rng.uniform(2.0, 4.0) * np.array([1.0, 0.0, 0.0])
        windows.append(np.vstack([np.zeros((1, 3)), np.cumsum(steps, axis=0)]))
    return torch.as_tensor(np.stack(windows), dtype=torch.float32)


def test_the_autocorrelation_term_tells_a_cycle_from_varied_motion_and_reaches_the_actor(tmp_path):
    preset = dataclasses.replace(TINY, window_steps=30, episode_steps=29, distribution_every=10,
                                 distribution_autocorrelation_weight=1.0, distribution_autocorrelation_lags=12)
    rng = np.random.default_rng(3)
    walk = lambda count: torch.as_tensor(np.cumsum(rng.normal(size=(count, 30, 3)) * 3.0, axis=1),
                                         dtype=torch.float32)
    profiles = demonstration_profiles_of(walk(60).numpy(), preset)
    assert profiles.autocorrelation is not None and profiles.autocorrelation.shape == (60, 12)
    like, cycle = walk(8), _zigzag(8, 30, 8, rng)
    assert float(distribution_term(cycle, profiles, preset)) > 3 * float(distribution_term(like, profiles, preset))
    # G = a walk plus a small zigzag: the walk hides the cycle from G's windows, not from the offset's
    content = walk(8)
    styled = content + 0.3 * _zigzag(8, 30, 8, rng)
    of_offset = dataclasses.replace(preset, distribution_autocorrelation_of="offset")
    assert float(distribution_term(styled, profiles, of_offset, content)) > 2 * float(
        distribution_term(styled, profiles, preset, content))
    with pytest.raises(ValueError, match="needs the episodes' content"):
        distribution_term(styled, profiles, of_offset)
    with pytest.raises(ValueError, match="distribution_autocorrelation_of"):
        dataclasses.replace(preset, distribution_autocorrelation_of="operator")
    off = dataclasses.replace(preset, distribution_autocorrelation_weight=0.0)
    assert demonstration_profiles_of(walk(4).numpy(), off).autocorrelation is None
    with pytest.raises(ValueError, match="distribution_autocorrelation_lags"):
        dataclasses.replace(preset, distribution_autocorrelation_lags=28)  # more lags than the window has
    with pytest.raises(ValueError, match="distribution_autocorrelation_weight"):
        dataclasses.replace(preset, distribution_autocorrelation_weight=-1.0)
    # in training: the term changes the updates from the second on
    small = dataclasses.replace(TINY, distribution_autocorrelation_weight=5.0, distribution_autocorrelation_lags=5)
    torch.manual_seed(0)
    loss_network = Autoencoder(channels=8).eval()
    data = procedural_style_data("angry", small)
    data = dataclasses.replace(data, windows=data.windows[:, :small.window_steps] - data.windows[:, :1])
    with_term = train_backprop(_config(tmp_path, "a", preset=small), data, loss_network)
    without = train_backprop(_config(tmp_path, "b"), data, loss_network)
    assert with_term.returns[0] == without.returns[0]
    assert with_term.returns[1:] != without.returns[1:]


def test_intent_repeats_runs_each_content_under_other_intents():
    preset = dataclasses.replace(TINY, intent_channels=2, backprop_batch_episodes=4, intent_repeats=2)
    windows = procedural_style_data("happy", preset).windows[:, :preset.window_steps]
    episodes = sample_episodes(np.random.default_rng(3), preset, windows - windows[:, :1], 4)
    for field in (episodes.content, episodes.style, episodes.start):
        assert torch.equal(field[0], field[1]) and torch.equal(field[2], field[3])
    assert not torch.equal(episodes.content[0], episodes.content[2])
    assert episodes.intent is not None and not torch.allclose(episodes.intent[0], episodes.intent[1])
    with pytest.raises(ValueError, match="cannot hold each content 2 times"):
        sample_episodes(np.random.default_rng(3), preset, windows, 3)
    with pytest.raises(ValueError, match="divide backprop_batch_episodes"):
        dataclasses.replace(preset, intent_repeats=3)
    with pytest.raises(ValueError, match="needs intent_channels"):
        dataclasses.replace(preset, intent_channels=0)


def test_an_actor_with_window_codes_reads_its_episodes_window_code_and_learns_the_codes(tmp_path):
    preset = dataclasses.replace(TINY, intent_channels=2, intent_source="window")
    windows = procedural_style_data("happy", preset).windows[:, :preset.window_steps]
    windows = windows - windows[:, :1]
    episodes = sample_episodes(np.random.default_rng(1), preset, windows, 3)
    assert episodes.intent is None and episodes.window is not None
    np.testing.assert_array_equal(episodes.style.numpy(), windows[episodes.window.numpy()].astype(np.float32))
    # the same seed draws the same episodes as an actor without an intent does
    plain = sample_episodes(np.random.default_rng(1), TINY, windows, 3)
    assert torch.equal(plain.content, episodes.content) and torch.equal(plain.style, episodes.style)

    torch.manual_seed(0)
    actor = Actor(dataclasses.replace(preset, intent_windows=len(windows))).eval()
    generated = rollout(actor, preset, episodes)[0]
    other = dataclasses.replace(episodes, window=(episodes.window + 1) % len(windows))  # other windows' codes
    assert not torch.allclose(rollout(actor, preset, other)[0], generated)
    generated.pow(2).mean().backward()
    touched = actor.window_codes.grad.abs().sum(dim=1) > 0
    assert set(np.flatnonzero(touched.numpy())) == set(episodes.window.tolist())  # only the episodes' codes

    # trained: the policy file keeps one code per training window, and its online intent walks through them
    result = train_backprop(_config(tmp_path, "codes", preset=preset), procedural_style_data("calm", preset),
                            Autoencoder(channels=8))
    loaded = load_policy(result.weights_path)
    assert loaded.window_codes.shape == (len(procedural_style_data("calm", preset).windows), 2)
    torch.testing.assert_close(loaded.window_codes, result.actor.window_codes)
    online = OnlineStyleTransfer(loaded, window_steps=preset.window_steps)
    assert isinstance(online._intent, WindowCodeSchedule)


def test_window_codes_need_an_intent_and_one_copy_per_content():
    with pytest.raises(ValueError, match="intent_source 'window' needs intent_channels"):
        dataclasses.replace(TINY, intent_source="window")
    with pytest.raises(ValueError, match="intent_source must be one of"):
        dataclasses.replace(TINY, intent_channels=2, intent_source="noise")
    with pytest.raises(ValueError, match="needs intent_windows"):
        Actor(dataclasses.replace(TINY, intent_channels=2, intent_source="window"))


def test_a_per_window_kinematic_reference_scores_each_episode_against_its_own_window():
    pooled_preset = dataclasses.replace(TINY, reward=dataclasses.replace(TINY.reward, kinematic=1.0))
    window_preset = dataclasses.replace(pooled_preset, kinematic_reference="window")
    windows = procedural_style_data("happy", TINY).windows[:, :TINY.window_steps]
    windows = windows - windows[:, :1]
    windows[1] *= 3.0  # a window three times as fast as the others
    episodes = sample_episodes(np.random.default_rng(4), TINY, windows, 3)
    episodes.style[:] = torch.as_tensor(windows[1])
    pooled = kinematic_target(torch.as_tensor(windows, dtype=torch.float32), TINY.kinematic_span)
    loss_network = Autoencoder(channels=8).eval().requires_grad_(False)
    steps = torch.diff(episodes.style, dim=1)  # G repeats the fast window's steps over the whole episode
    repeated = steps.repeat(1, TINY.episode_steps // steps.shape[1] + 1, 1)[:, :TINY.episode_steps]
    generated = torch.cat([torch.zeros(3, 1, 3), torch.cumsum(repeated, dim=1)], dim=1)
    totals = {p.kinematic_reference: episode_returns(loss_network, p, episodes, generated,
                                                     torch.zeros(3, TINY.episode_steps), pooled)[1]["kinematic"]
              for p in (pooled_preset, window_preset)}
    # G moves as the fast window does: it meets that window's statistics, not the pool's
    assert totals["window"] < 0.5 * totals["pooled"]
    with pytest.raises(ValueError, match="kinematic_reference must be one of"):
        dataclasses.replace(TINY, kinematic_reference="take")
