"""The discrete NPST games: catch-ball and the grid-world, their rules and rendered frames."""

import numpy as np
import pytest

from policies.npst.games import CatchGame, CatchStart, GridStart, GridWorld
from policies.npst.presets import get_preset


def test_catch_ball_falls_and_is_caught_under_the_paddle():
    preset = get_preset("fast", "catch")
    game = CatchGame(preset)
    obs = game.reset(CatchStart(ball_column=5, paddle=5))  # 19 steps to fall
    assert obs.shape == (preset.frames, preset.height, preset.width) and obs.dtype == np.float32
    while not game.done:
        obs = game.step(1)
    assert game.steps == preset.height - 1 and game.won
    assert obs[-1, -1, 4:7].tolist() == [1, 1, 1]  # the paddle, three cells wide, with the ball on it


def test_catch_ball_lost_and_paddle_kept_on_the_board():
    game = CatchGame(get_preset("fast", "catch"))
    game.reset(CatchStart(ball_column=9, paddle=1))
    for _ in range(3):
        game.step(0)
    assert game.paddle == 1 and game.history == [1, 1, 1]
    while not game.done:
        game.step(1)
    assert not game.won
    with pytest.raises(RuntimeError):
        game.step(1)


def test_catch_frames_at_the_thesis_resolution_and_evaluation_starts():
    preset = get_preset("thesis", "catch")
    game = CatchGame(preset)
    obs = game.reset(game.evaluation_start(3))
    assert obs.shape == (4, 80, 80)  # 20 rows x 4 px, 10 columns x 8 px
    starts = [game.evaluation_start(s) for s in range(10)]
    assert all(s.paddle == 1 and s.ball_column >= 5 for s in starts)
    assert starts == [game.evaluation_start(s) for s in range(10)]  # seeded


def test_grid_shortest_path_is_16_steps_and_episodes_cap_at_50():
    preset = get_preset("fast", "grid")
    game = GridWorld(preset)
    game.reset(game.evaluation_start(0))
    for action in [0] * 4 + [3] * 12:  # up 4, right 12
        game.step(action)
    assert game.done and game.won and game.steps == 16
    game.reset(GridStart(15, 0))
    while not game.done:
        game.step(1)  # down at the bottom: stays
    assert game.steps == 50 and not game.won and game.position == (15, 0)
    assert game.history == [15, 15, 15]
