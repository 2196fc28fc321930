"""Scripted demonstrators: seeded, and they behave as the thesis describes."""

import numpy as np

from policies.npst.demonstrators import demonstrate
from policies.npst.latent import latent_mdp
from policies.npst.presets import get_preset


def _demos(task, policy, seed=0):
    preset = get_preset("fast", task)
    return demonstrate(preset, policy, latent_mdp(preset, policy), seed)


def test_five_seeded_demonstrations_each():
    for task in ("catch", "grid"):
        for policy in ("content", "nervous", "fall"):
            demos = _demos(task, policy)
            assert len(demos) == 5
            assert demos == _demos(task, policy)
            assert demos != _demos(task, policy, seed=1)


def test_content_demonstrators_solve_the_task():
    assert sum(d.won for d in _demos("catch", "content")) >= 4
    grid = _demos("grid", "content")
    assert all(d.won for d in grid)
    preset = get_preset("fast", "grid")
    for demo in grid:  # shortest paths: as many steps as the Manhattan distance
        r, c = divmod(demo.states[0], preset.width)
        assert len(demo.actions) == abs(r - preset.grid_target[0]) + abs(c - preset.grid_target[1])


def test_styles_ignore_the_task():
    assert all(set(d.actions) == {0} for d in _demos("catch", "fall"))  # always left
    for demo in _demos("catch", "nervous"):
        moves = np.array(demo.actions) - 1
        assert np.all(moves != 0) and np.all(moves[1:] == -moves[:-1])  # right-left-right...
    for demo in _demos("grid", "fall"):
        assert set(demo.actions) == {1}
    for demo in _demos("grid", "nervous"):
        assert set(demo.actions) <= {0, 1} and not demo.won
