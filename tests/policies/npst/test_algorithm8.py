"""Algorithm 8 on the real games and networks (untrained, small): the two steps do what they should."""

import copy

import numpy as np
import pytest
import torch

from policies.npst.algorithm8 import npst_run, play, state_bank, style_step
from policies.npst.networks import QNetwork, flat_weights, weight_distance
from policies.npst.presets import get_preset
from tests.npst_helpers import one_torch_thread  # noqa: F401 - autouse fixture


def _nets(task):
    preset = get_preset("quick", task).replace(npst_bank_episodes=4)
    n = 3 if task == "catch" else 4
    torch.manual_seed(1)
    content, style = QNetwork(preset, n).eval(), QNetwork(preset, n).eval()
    return preset, content, style


def test_generated_starts_as_the_style_and_moves_towards_content():
    preset, content, style = _nets("catch")
    episode, generated = npst_run(preset, content, style, seed=0)
    assert episode.l_style[0] == 0.0  # G is a copy of S when it first acts
    assert episode.steps == preset.height - 1 == len(episode.l_content) == len(episode.actions)
    assert episode.l_style_final > 0
    pulled, _ = npst_run(preset.replace(lbfgs_step=1.0), content, style, seed=0)  # a stronger style step
    assert 0 < pulled.l_style_final < episode.l_style_final
    alone = play(preset, style, content, seed=0, label="style")
    assert episode.l_content[0] == pytest.approx(alone.l_content[0])  # same first state, same network
    assert episode.l_content[-1] < alone.l_content[-1]
    assert weight_distance(generated, style) == pytest.approx(episode.l_style_final, rel=1e-4)


def test_runs_are_seeded():
    preset, content, style = _nets("grid")
    preset = preset.replace(max_steps=8)
    a, _ = npst_run(preset, content, style, seed=4)
    b, _ = npst_run(preset, content, style, seed=4)
    assert a.actions == b.actions and a.l_content == b.l_content and a.l_style == b.l_style


def test_style_step_pulls_a_fixed_distance_and_the_squared_norm_resets():
    preset, content, style = _nets("grid")
    anchor = flat_weights(style)
    moved = copy.deepcopy(style)
    with torch.no_grad():
        for p in moved.parameters():
            p.add_(0.01 * torch.randn_like(p))
    start = weight_distance(moved, style)
    unsquared = copy.deepcopy(moved)
    after = style_step(unsquared, anchor, preset.replace(lbfgs_iterations=3, lbfgs_step=0.5))
    assert after == pytest.approx(start - 1.5, abs=1e-3)
    squared = copy.deepcopy(moved)
    assert style_step(squared, anchor, preset.replace(lbfgs_iterations=2), style_norm="squared") < 1e-4
    assert weight_distance(squared, style) < 1e-4


def test_squared_norm_with_ten_iterations_leaves_generated_acting_as_the_style():
    preset, content, style = _nets("grid")
    preset = preset.replace(max_steps=10)
    episode, _ = npst_run(preset, content, style, seed=0, style_norm="squared")
    alone = play(preset, style, content, seed=0, label="style")
    assert max(episode.l_style) < 1e-3
    assert episode.actions == alone.actions[:len(episode.actions)]


def test_box_bounds_hold_every_weight_near_the_style():
    preset, content, style = _nets("catch")
    preset = preset.replace(lbfgs_bounds=1e-3, lbfgs_iterations=1)
    _, generated = npst_run(preset, content, style, seed=0)
    assert float((flat_weights(generated) - flat_weights(style)).abs().max()) <= 1e-3 + 1e-7
    assert np.isfinite(weight_distance(generated, style))


def test_bank_share_sets_where_the_content_batch_comes_from():
    preset, content, style = _nets("catch")
    bank = {state.tobytes() for state in state_bank(preset, content, seed=0)}

    def bank_rows_per_batch(share):
        shares = []

        def count(_module, inputs):  # G is a deep copy of S, this hook with it
            if len(inputs[0]) == preset.npst_batch:
                shares.append(sum(row.numpy().tobytes() in bank for row in inputs[0]))

        hook = style.register_forward_pre_hook(count)
        try:
            npst_run(preset.replace(npst_bank_share=share), content, style, seed=0)
        finally:
            hook.remove()
        return np.mean(shares)

    half = bank_rows_per_batch(0.5)
    assert bank_rows_per_batch(1.0) >= preset.npst_batch - 1
    assert half >= (preset.npst_batch - 1) // 2
    assert bank_rows_per_batch(0.0) < half / 4  # the run's own states, some of which the bank holds too
    with pytest.raises(ValueError, match="npst_bank_share"):
        preset.replace(npst_bank_share=1.5)


def test_more_episodes_replay_the_start_and_score_the_last():
    preset, content, style = _nets("grid")
    preset = preset.replace(max_steps=6, npst_episodes=2)
    episode, _ = npst_run(preset, content, style, seed=2)
    assert len(episode.actions) == len(episode.l_content) > episode.steps  # both episodes' steps, the last's count
    first_start = episode.positions[0]
    assert episode.positions[len(episode.actions) - episode.steps + 1] == first_start  # the second began there too
    with pytest.raises(ValueError, match="npst_episodes"):
        preset.replace(npst_episodes=0)
