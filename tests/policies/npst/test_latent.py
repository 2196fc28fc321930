"""The IRL latent MDPs follow the real games step by step, and their features are the thesis' ones."""

import numpy as np
import pytest

from policies.npst.games import make_game
from policies.npst.latent import latent_mdp
from policies.npst.presets import POLICIES, get_preset


@pytest.mark.parametrize("task", ["catch", "grid"])
@pytest.mark.parametrize("policy", POLICIES)
def test_transitions_match_the_game(task, policy):
    preset = get_preset("fast", task)
    mdp = latent_mdp(preset, policy)
    game = make_game(preset)
    rng = np.random.default_rng(0)
    assert mdp.features.min() >= 0 and mdp.features.max() <= 1
    for _ in range(5):
        game.reset(game.random_start(rng))
        while not game.done:
            before = mdp.index(game)
            action = int(rng.integers(game.n_actions))
            game.step(action)
            assert mdp.next_state[before, action] == mdp.index(game)


def test_named_features():
    catch, grid = get_preset("fast", "catch"), get_preset("fast", "grid")
    assert latent_mdp(catch, "content").feature_names == ("aligned",)
    assert latent_mdp(catch, "fall").feature_names == ("moved left",)
    assert latent_mdp(grid, "content").feature_names == ("at target",)
    assert latent_mdp(grid, "fall").feature_names == ("bottom row",)
    nervous = latent_mdp(grid, "nervous")
    assert nervous.n_states == 16 ** 3 and nervous.feature_names[0] == "same start and end"
    # (row 5, row 6, row 5): back where it started after a move
    assert nervous.features[5 * 256 + 6 * 16 + 5].tolist() == [1.0, 1.0]
