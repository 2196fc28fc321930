"""The small latent MDPs that deep MaxEnt IRL works on, with the hand-crafted features phi(s) in [0, 1]^k.

One :class:`LatentMDP` per (task, policy), as Tables 11 and 12 give them:

=========  ==========================================  ===========================================
           catch-ball                                  grid-world
=========  ==========================================  ===========================================
content    (ball column, ball row, paddle): "aligned"  the 256 cells: "at target"
nervous    last 3 paddle positions: "same start and    vertical position x the last 3 steps (16^3):
           end", "moved"                               "same start and end", "moved"
fall       last 3 paddle positions: "moved left"       the 256 cells: "bottom row"
=========  ==========================================  ===========================================

"moved left" counts a paddle held against the left wall too (ours: otherwise the best way to earn
"moved left" at the wall is to step right and back). "moved" (the middle position differs from the last) is ours: with "same start and end" alone, standing
still is as good as the nervous back-and-forth, and the IRL cannot tell them apart.

Transitions are deterministic (``next_state[s, a]``); terminal states (the ball on the bottom row, the
grid target for content) loop on themselves. ``index(game)`` maps a live game to its latent state.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from policies.npst.games import CatchGame, GridWorld
from policies.npst.presets import Preset


@dataclass(frozen=True)
class LatentMDP:
    name: str
    next_state: np.ndarray  # (n, actions) int
    features: np.ndarray  # (n, k) float in [0, 1]
    feature_names: tuple[str, ...]
    index: Callable[[Any], int]  # takes the live game of the MDP's task: a CatchGame or a GridWorld

    @property
    def n_states(self) -> int:
        return int(self.next_state.shape[0])

    @property
    def n_actions(self) -> int:
        return int(self.next_state.shape[1])


def _history_mdp(name: str, positions: int, deltas: tuple[int, ...], lo: int, hi: int,
                 features: Callable[[np.ndarray, np.ndarray, np.ndarray], list[np.ndarray]],
                 feature_names: tuple[str, ...]) -> LatentMDP:
    """States (p2, p1, p0): the position two steps ago, one step ago and now; index p2 * P^2 + p1 * P + p0."""
    p2, p1, p0 = (grid.ravel() for grid in np.meshgrid(np.arange(positions), np.arange(positions),
                                                        np.arange(positions), indexing="ij"))
    nxt = np.stack([p1 * positions ** 2 + p0 * positions + np.clip(p0 + d, lo, hi) for d in deltas], axis=1)
    phi = np.stack(features(p2, p1, p0), axis=1).astype(np.float32)

    def index(game) -> int:
        a, b, c = game.history
        return int(a * positions ** 2 + b * positions + c)

    return LatentMDP(name, nxt, phi, feature_names, index)


def _same_start_and_end(p2, p1, p0):
    return [(p2 == p0).astype(float), (p1 != p0).astype(float)]


def catch_content(preset: Preset) -> LatentMDP:
    w, h, half = preset.width, preset.height, preset.paddle_width // 2
    bx, by, px = (grid.ravel() for grid in np.meshgrid(np.arange(w), np.arange(h), np.arange(w), indexing="ij"))

    def flat(bx_, by_, px_):
        return (bx_ * h + by_) * w + px_

    terminal = by == h - 1
    nxt = np.stack([np.where(terminal, flat(bx, by, px),
                             flat(bx, np.minimum(by + 1, h - 1), np.clip(px + d, half, w - 1 - half)))
                    for d in (-1, 0, 1)], axis=1)
    phi = (np.abs(bx - px) <= half).astype(np.float32)[:, None]

    def index(game: CatchGame) -> int:
        return int(flat(game.ball[0], game.ball[1], game.paddle))

    return LatentMDP("catch/content", nxt, phi, ("aligned",), index)


def catch_style(preset: Preset, style: str) -> LatentMDP:
    half = preset.paddle_width // 2
    lo, hi = half, preset.width - 1 - half
    if style == "nervous":
        return _history_mdp("catch/nervous", preset.width, (-1, 0, 1), lo, hi, _same_start_and_end,
                            ("same start and end", "moved"))
    # "moved left", or held against the left wall: there the paddle cannot move left, and a right-left
    # wiggle would otherwise earn more than keeping left
    return _history_mdp("catch/fall", preset.width, (-1, 0, 1), lo, hi,
                        lambda p2, p1, p0: [((p0 < p1) | ((p0 == lo) & (p1 == lo))).astype(float)], ("moved left",))


def grid_cells(preset: Preset, policy: str) -> LatentMDP:
    rows, cols = preset.height, preset.width
    r, c = np.divmod(np.arange(rows * cols), cols)
    target = preset.grid_target[0] * cols + preset.grid_target[1]
    nxt = np.stack([np.clip(r + dr, 0, rows - 1) * cols + np.clip(c + dc, 0, cols - 1) for dr, dc in GridWorld.MOVES],
                   axis=1)
    if policy == "content":
        nxt[target] = target  # the episode ends there
        phi, names = (np.arange(rows * cols) == target).astype(np.float32)[:, None], ("at target",)
    else:
        phi, names = (r == rows - 1).astype(np.float32)[:, None], ("bottom row",)

    def index(game: GridWorld) -> int:
        return int(game.position[0] * cols + game.position[1])

    return LatentMDP(f"grid/{policy}", nxt, phi, names, index)


def grid_nervous(preset: Preset) -> LatentMDP:
    # up, down change the row; left, right keep it
    return _history_mdp("grid/nervous", preset.height, (-1, 1, 0, 0), 0, preset.height - 1, _same_start_and_end,
                        ("same start and end", "moved"))


def latent_mdp(preset: Preset, policy: str) -> LatentMDP:
    if preset.task == "catch":
        return catch_content(preset) if policy == "content" else catch_style(preset, policy)
    return grid_nervous(preset) if policy == "nervous" else grid_cells(preset, policy)
