import dataclasses

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer, PolicyFileError, blend, load_style_policies
from policies.npst3.policy_file import save_policy
from policies.npst3.presets import CPU, with_overrides


def _constant_actor(preset, action_mm):
    """A real actor whose output is a fixed action (zero last-layer weights, bias = atanh(action / max))."""
    actor = Actor(preset).eval()
    with torch.no_grad():
        actor.output.weight.zero_()
        actor.output.bias.copy_(torch.atanh(torch.as_tensor(action_mm) / actor.max_action_mm))
    actor.info = {"style": "calm", "preset": preset, "loss_network": Autoencoder(channels=8).eval()}
    return actor


def _run(online, operator_m, robot_m, steps):
    online.reset(operator_m(0), robot_m)
    targets, robot = [], robot_m
    for t in range(1, steps + 1):
        robot = online.step(operator_m(t), robot)  # ideal tracking robot
        targets.append(robot)
    return np.asarray(targets)


def test_windows_fill_with_padding_and_restart_every_49_steps():
    online = OnlineStyleTransfer(_constant_actor(CPU, [1.0, 0, 0]))
    operator = lambda t: np.array([0.4 + 0.003 * t, 0.0, 0.3])
    online.reset(operator(0), operator(0))
    robot = operator(0)
    for t in range(1, 5):
        robot = online.step(operator(t), robot)
    assert online.window_content.shape == (5, 3) and online.window_generated.shape == (5, 3)
    np.testing.assert_allclose(online.window_content[0], 0.0)
    for t in range(5, 50):
        robot = online.step(operator(t), robot)
    assert online.windows_started == 1 and len(online.window_generated) == 50  # 49 steps fill a window
    robot = online.step(operator(50), robot)
    assert online.windows_started == 2 and len(online.window_generated) == 2
    assert set(online.last_losses) == {"content", "style", "p", "ep", "v", "kinematic"}
    assert all(np.isfinite(v) for v in online.last_losses.values())


def test_losses_are_those_of_the_last_step_whenever_they_are_read():
    operator = lambda t: np.array([0.4 + 0.1 * np.sin(t / 15), 0.05 * np.cos(t / 10), 0.3])
    actor = _constant_actor(CPU, [1.0, -0.5, 0])
    every_step, now_and_then = OnlineStyleTransfer(actor), OnlineStyleTransfer(actor)
    for online in (every_step, now_and_then):
        online.reset(operator(0), operator(0))
    robot_a = robot_b = operator(0)
    read = {}
    for t in range(1, 80):
        robot_a = every_step.step(operator(t), robot_a)
        losses = dict(every_step.last_losses)
        robot_b = now_and_then.step(operator(t), robot_b)
        np.testing.assert_array_equal(robot_a, robot_b)  # reading the losses does not change the motion
        if t in (30, 31, 60):
            read[t] = dict(now_and_then.last_losses)
            assert read[t] == losses
    assert read[30] != read[31]  # a step makes the losses it read before stale


@pytest.mark.parametrize("overrides", [[], ["window_mode=sliding", "trainer=backprop", "intent_channels=3"]])
def test_the_runners_traced_actor_moves_as_the_policy_itself(overrides):
    torch.manual_seed(3)
    actor = Actor(with_overrides(CPU, overrides)).eval()
    actor.info = {"style": "calm", "preset": with_overrides(CPU, overrides), "loss_network": None}
    operator = lambda t: np.array([0.4 + 0.1 * np.sin(t / 15), 0.05 * np.cos(t / 10), 0.3])
    traced, eager = OnlineStyleTransfer(actor, intent_seed=5), OnlineStyleTransfer(actor, intent_seed=5)
    eager._actor = actor  # the module as trained, called layer by layer
    moved = _run(traced, operator, operator(0), 120)
    np.testing.assert_allclose(moved, _run(eager, operator, operator(0), 120), atol=1e-6)  # m: a micrometre
    assert np.ptp(moved - np.array([operator(t) for t in range(1, 121)]), axis=0).max() > 1e-4  # it does move


def test_content_offset_policy_stays_anchored_to_operator():
    preset = dataclasses.replace(CPU, action_mode="content_offset", action_scale=0.05)
    online = OnlineStyleTransfer(_constant_actor(preset, [10.0, 0, 0]))  # always 10 mm off in x
    operator = lambda t: np.array([0.4 + 0.1 * np.sin(t / 15), 0.05 * np.cos(t / 10), 0.3])
    targets = _run(online, operator, operator(0), 300)  # six windows
    distance = np.linalg.norm(targets - np.array([operator(t) for t in range(1, 301)]), axis=1)
    np.testing.assert_allclose(distance, 0.01, atol=1e-4)  # exactly the policy's offset, in every window


def test_content_velocity_policy_stays_within_its_offset_limit_over_many_windows():
    assert CPU.action_mode == "content_velocity"
    online = OnlineStyleTransfer(_constant_actor(CPU, [5.0, 0, -2.0]))  # keeps pushing away from the operator
    operator = lambda t: np.array([0.4 + 0.1 * np.sin(t / 15), 0.05 * np.cos(t / 10), 0.3])
    targets = _run(online, operator, operator(0), 300)
    offset_mm = (targets - np.array([operator(t) for t in range(1, 301)])) * 1000.0
    assert np.abs(offset_mm).max() <= CPU.offset_limit_mm + 1e-6
    np.testing.assert_allclose(offset_mm[-100:], np.tile([CPU.offset_limit_mm, 0, -CPU.offset_limit_mm], (100, 1)),
                               atol=1e-6)  # pinned at the limit, not drifting


def test_a_tapered_offset_limit_hands_each_window_over_close_to_the_operator():
    preset = with_overrides(CPU, ["offset_limit_mm=30", "offset_limit_end_mm=12"])
    online = OnlineStyleTransfer(_constant_actor(preset, [5.0, 0, -2.0]))
    operator = lambda t: np.array([0.4 + 0.1 * np.sin(t / 15), 0.05 * np.cos(t / 10), 0.3])
    targets = _run(online, operator, operator(0), 300)
    widest_mm = np.abs((targets - np.array([operator(t) for t in range(1, 301)])) * 1000.0).max(axis=1)
    assert widest_mm.max() == pytest.approx(30.0)  # mid-window: the full limit
    window_ends = np.flatnonzero(widest_mm[5:] <= 12.0 + 1e-6) + 5  # after the first window's start
    assert len(window_ends) == 6 and np.all(np.diff(window_ends) == 49)  # every window ends within 12 mm


def test_velocity_policy_does_not_drift_over_many_windows():
    preset = dataclasses.replace(CPU, action_mode="velocity")
    online = OnlineStyleTransfer(_constant_actor(preset, [2.0, 0, 0]))  # keeps walking away at 2 mm/step
    operator = lambda t: np.array([0.4, 0.0, 0.3])
    targets = _run(online, operator, operator(0), 600)  # twelve windows
    distance = np.linalg.norm(targets - operator(0), axis=1)
    assert distance[-150:].max() <= distance[:150].max() + 1e-3  # bounded: no accumulation


def test_windows_join_without_jump():
    online = OnlineStyleTransfer(_constant_actor(CPU, [5.0, -5.0, 0]))
    operator = lambda t: np.array([0.4 + 0.002 * t, 0.0, 0.3])
    targets = _run(online, operator, operator(0), 150)
    steps = np.linalg.norm(np.diff(targets, axis=0), axis=1)
    assert steps.max() < 0.01  # never more than the operator's 2 mm plus a few mm of correction


def test_load_style_policies_names_the_bad_file(tmp_path):
    save_policy(tmp_path / "calm.pt", Actor(CPU), CPU, "calm", Autoencoder(channels=8), {})
    policies = load_style_policies(tmp_path, ["calm"])
    assert set(policies) == {"calm"} and policies["calm"].info["style"] == "calm"
    with pytest.raises(PolicyFileError, match="sad.pt"):
        load_style_policies(tmp_path, ["calm", "sad"])
    np.testing.assert_allclose(blend(np.zeros(3), np.ones(3), 0.25), [0.25] * 3)
    np.testing.assert_allclose(blend(np.zeros(3), np.ones(3), 2.0), [1.0] * 3)


@pytest.mark.parametrize("overrides", [{}, {"offset_leak_time_s": 0.5}])
def test_sliding_policy_online_is_exactly_its_training_environment(overrides):
    """The daemon's runtime and the training episode turn the same operator stream into the same points
    (with a leaking offset too)."""
    from policies.npst3.environment import StyleEpisode, content_walk
    from policies.npst3.presets import SLIDING

    preset = dataclasses.replace(SLIDING, initial_offset_mm=0.0, episode_steps=79, **overrides)
    torch.manual_seed(3)
    actor = Actor(preset).eval()
    actor.info = {"style": "calm", "preset": preset, "loss_network": Autoencoder(channels=8).eval()}
    styles = np.cumsum(np.random.default_rng(0).normal(size=(2, 50, 3)), axis=1)
    env = StyleEpisode(preset, Autoencoder(channels=8), styles - styles[:, :1], seed=0)
    obs = env.reset()
    base = np.array([450.0, -20.0, 380.0])
    content = content_walk(np.random.default_rng(4), preset, preset.episode_steps + 1)
    env.content = content.copy()
    obs = env.observation()
    done = False
    while not done:
        with torch.no_grad():
            action = actor(*(torch.as_tensor(x, dtype=torch.float32)[None] for x in obs))[0].numpy()
        obs, _, done, _ = env.step(action.astype(np.float64))
    online = OnlineStyleTransfer(actor)
    online.reset((base + content[0]) / 1000.0, (base + content[0]) / 1000.0)
    targets = [online.step((base + c) / 1000.0, np.zeros(3)) * 1000.0 for c in content[1:]]
    np.testing.assert_allclose(np.asarray(targets) - base, env.generated[1:], atol=1e-3)
    assert online.windows_started == 1  # a stream, never a window restart


def test_a_warm_pass_changes_nothing_a_step_returns():
    from policies.npst3.presets import BACKPROP

    intent = dataclasses.replace(BACKPROP, initial_offset_mm=0.0, intent_channels=3)
    operator = lambda t: np.array([0.4 + 0.1 * np.sin(t / 15), 0.05 * np.cos(t / 10), 0.3])
    for preset in (CPU, intent):
        torch.manual_seed(3)
        actor = Actor(preset).eval()
        actor.info = {"style": "calm", "preset": preset, "loss_network": None}
        plain, warmed = OnlineStyleTransfer(actor, intent_seed=5), OnlineStyleTransfer(actor, intent_seed=5)
        plain.reset(operator(0), operator(0))
        warmed.reset(operator(0), operator(0))
        robot = operator(0)
        for t in range(1, 60):
            warmed.warm()
            target = plain.step(operator(t), robot)
            np.testing.assert_array_equal(warmed.step(operator(t), robot), target)
            robot = target


@pytest.mark.parametrize("overrides", [{}, {"action_mode": "content_offset", "actor_reads_generated": False},
                                       {"action_mode": "squashed_tempo"},
                                       {"actor_reads_generated": False, "offset_leak_time_s": 0.5}])
def test_an_intent_policy_online_is_its_training_rollout_on_the_same_intent(overrides):
    """The runtime feeds the actor the intent it draws (seeded) exactly as the trainer's rollout does; a
    content_offset actor (the offset itself, no state of its own) too, and a tempo actor slowed to a crawl
    (its fourth output near -1); each stays within its bound."""
    from policies.npst3.environment import content_walk
    from policies.npst3.intent import intent_sequences
    from policies.npst3.presets import BACKPROP
    from policies.npst3.train_backprop import EpisodeBatch, rollout

    preset = dataclasses.replace(BACKPROP, initial_offset_mm=0.0, episode_steps=79, intent_channels=3, **overrides)
    torch.manual_seed(3)
    actor = Actor(preset).eval()
    if preset.action_mode == "squashed_tempo":
        with torch.no_grad():
            actor.output.bias[3] = -3.0
    actor.info = {"style": "calm", "preset": preset, "loss_network": Autoencoder(channels=8).eval()}
    content = content_walk(np.random.default_rng(4), preset, preset.episode_steps + 1)
    intent = intent_sequences(np.random.default_rng(11), preset, 1, preset.episode_steps)
    as_tensor = lambda x: torch.as_tensor(x, dtype=torch.float32)[None]
    episode = EpisodeBatch(as_tensor(content), as_tensor(np.zeros((50, 3))), torch.zeros(1, 3),
                           torch.as_tensor(intent, dtype=torch.float32))
    with torch.no_grad():
        trained = rollout(actor, preset, episode)[0][0].numpy()
    base = np.array([450.0, -20.0, 380.0])
    online = OnlineStyleTransfer(actor, intent_seed=11)
    online.reset((base + content[0]) / 1000.0, (base + content[0]) / 1000.0)
    targets = [online.step((base + c) / 1000.0, np.zeros(3)) * 1000.0 for c in content[1:]]
    np.testing.assert_allclose(np.asarray(targets) - base, trained[1:], atol=1e-3)
    offsets = np.abs(np.asarray(targets) - base - content[1:])
    assert offsets.max() <= actor.offset_limits_mm[-1] + 1e-6
    if preset.action_mode == "squashed_tempo":  # far slower than the operator while the offset has room
        steps = lambda x: np.linalg.norm(np.diff(x, axis=0), axis=1)
        assert np.all(steps(np.asarray(targets)[:3]) < 0.5 * steps(content[1:4]))
    actor.info["preset"] = dataclasses.replace(preset, intent_channels=0, window_mode="restart")
    with pytest.raises(ValueError, match="sliding windows only"):
        OnlineStyleTransfer(actor)


def test_sliding_policy_has_no_jump_where_a_window_would_restart():
    from policies.npst3.presets import SLIDING

    online = OnlineStyleTransfer(_constant_actor(SLIDING, [4.0, -3.0, 2.0]))
    operator = lambda t: np.array([0.4 + 0.004 * t, 0.0, 0.3])
    targets = _run(online, operator, operator(0), 160)
    steps = np.linalg.norm(np.diff(targets, axis=0), axis=1)[30:]  # once the offset has settled
    assert steps.max() <= 1.5 * np.median(steps)  # nothing happens at samples 49, 99, 149
    offsets = targets - np.array([operator(t) for t in range(1, 161)])
    assert np.all(np.abs(offsets) < SLIDING.offset_limit_mm / 1000.0)
