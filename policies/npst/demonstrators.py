"""Scripted, seeded demonstrators standing in for the thesis' human demonstrations.

Each plays the real game from a seeded random start and behaves as the thesis describes:

- catch content: moves the paddle towards the ball's column and waits under it (one step in ten it
  hesitates and stays, as a person would);
- catch nervous: fast small moves around one spot, right-left-right... from a random first direction;
- catch fall: keeps moving left, whatever the ball does;
- grid content: a shortest path to the target, vertical and horizontal moves in a random order;
- grid nervous: up-down-up... around its start row;
- grid fall: moves down to the bottom row and stays there.

A demonstration is the list of the game's states along the episode, as latent-state indices of the
policy's :class:`~policies.npst.latent.LatentMDP`, with the actions taken.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from policies.npst.games import CatchGame, GridWorld, make_game
from policies.npst.latent import LatentMDP
from policies.npst.presets import Preset

HESITATION = 0.1  # catch content: chance of staying put for a step


@dataclass(frozen=True)
class Demonstration:
    states: tuple[int, ...]  # latent indices, the start state first
    actions: tuple[int, ...]
    won: bool


def _catch_action(game: CatchGame, policy: str, step: int, phase: int, rng: np.random.Generator) -> int:
    if policy == "content":
        if rng.random() < HESITATION:
            return 1
        return int(np.sign(game.ball[0] - game.paddle)) + 1
    if policy == "nervous":
        direction = phase if step % 2 == 0 else -phase
        lo, hi = game.half, game.preset.width - 1 - game.half
        if not lo <= game.paddle + direction <= hi:  # at a wall: the move the wall allows
            direction = -direction
        return direction + 1
    return 0  # fall: left


def _grid_action(game: GridWorld, policy: str, step: int, phase: int, rng: np.random.Generator) -> int:
    if policy == "content":
        (r, c), (tr, tc) = game.position, game.target
        moves = ([0] if tr < r else [1] if tr > r else []) + ([2] if tc < c else [3] if tc > c else [])
        return int(rng.choice(moves))
    if policy == "nervous":
        up_first = phase < 0
        up = (step % 2 == 0) == up_first
        if game.position[0] == 0:
            up = False
        elif game.position[0] == game.preset.height - 1:
            up = True
        return 0 if up else 1
    return 1  # fall: down


def demonstrate(preset: Preset, policy: str, mdp: LatentMDP, seed: int) -> list[Demonstration]:
    """``preset.demonstrations`` seeded demonstrations of ``policy`` on the real game."""
    rng = np.random.default_rng([seed, 7, ("content", "nervous", "fall").index(policy)])
    demos = []
    for _ in range(preset.demonstrations):
        game = make_game(preset)
        game.reset_random(rng)
        phase = int(rng.choice((-1, 1)))
        states, actions = [mdp.index(game)], []
        while not game.done:
            if isinstance(game, CatchGame):
                action = _catch_action(game, policy, game.steps, phase, rng)
            else:
                action = _grid_action(game, policy, game.steps, phase, rng)
            game.step(action)
            actions.append(action)
            states.append(mdp.index(game))
        demos.append(Demonstration(tuple(states), tuple(actions), game.won))
    return demos
