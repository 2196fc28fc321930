"""Algorithm 8 (NPST, discrete actions) and the episodes that the tables measure.

One NPST run, for ``npst_episodes`` episodes (N; the thesis: one full episode), each from the same
evaluation start, the run's wins and steps those of the last, its L_content and L_style over all:

- the Generated policy G starts as a copy of the Style policy S, whose weights w_S are stored;
- at each environment step: act with a = argmax G(state); take one Adam step (``npst_lr``) of G
  towards q_C on a batch of ``npst_batch`` states, minimising the MSE between q_G and q_C; then an
  L-BFGS-B step
  (``lbfgs_iterations`` internal iterations) on L_style = ||w_G - w_S||_2 over G's weights, and set them.

**The unsquared norm.** ||w_G - w_S||_2 has a gradient (w_G - w_S) / ||w_G - w_S|| of unit length
wherever G is, and no curvature along the way back to S. So every L-BFGS-B iteration pulls G a fixed
distance (``lbfgs_step``) towards S, however far the content step took it: a constant pull, which the
content steps (whose length is set by Adam's lr, about lr x sqrt(weights)) can outrun, so G drifts
towards C at a bounded rate and never back beyond S. The squared norm ||w_G - w_S||^2 is a spring
instead: its curvature (2 I) is exactly what L-BFGS learns from one pair, so from the second
iteration on it steps straight onto w_S, undoing each content step in full (the grid-world's ten
iterations), and its gradient vanishes near S. ``style_norm="squared"`` in :func:`style_step`
shows it; the tests check both.

The batch (the thesis says only "batch 100"): the current state, then a share ``npst_bank_share`` drawn
from a bank of game states that Content's own episodes reach (``npst_bank_episodes`` from random starts,
epsilon-greedy; :func:`state_bank`) and the rest from the states the run has visited. With visited
states alone, G learns C's Q-values only where the style has taken it (for the nervous style, two
cells) and has nothing to go on one cell further (docs/experiments.md).

L_content is reported as ||q_G - q_C||_2 per state (the loss minimised is its mean square), averaged
over the states the run acted in; L_style as ||w_G - w_S||_2 when G acts, averaged over the run
(``l_style_final``: after the last step). It starts at 0.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import numpy as np
import torch
from torch import nn

from policies.npst.games import make_game
from policies.npst.lbfgsb import lbfgsb
from policies.npst.networks import flat_weights
from policies.npst.presets import Preset


@dataclass
class Episode:
    """One episode of a policy (or an NPST run): what the tables and the recording need."""

    label: str
    seed: int
    won: bool = False
    steps: int = 0
    actions: list[int] = field(default_factory=list)
    positions: list[tuple[int, ...]] = field(default_factory=list)  # grid (row, col) / catch (paddle, ball col, row)
    l_content: list[float] = field(default_factory=list)  # per step
    l_style: list[float] = field(default_factory=list)  # per step, when G acts (NPST runs only)
    l_style_final: float = float("nan")
    q_policy: list[np.ndarray] = field(default_factory=list)
    q_content: list[np.ndarray] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    seconds: float = 0.0  # wall time of the episode (of the whole run, for an NPST run)

    @property
    def mean_content(self) -> float:
        return float(np.mean(self.l_content)) if self.l_content else float("nan")

    @property
    def mean_style(self) -> float:
        return float(np.mean(self.l_style)) if self.l_style else float("nan")


def _position(game) -> tuple[int, ...]:
    if hasattr(game, "paddle"):
        return (game.paddle, game.ball[0], game.ball[1])
    return tuple(game.position)


def _q(net: nn.Module, obs: np.ndarray) -> np.ndarray:
    with torch.no_grad():
        return net(torch.from_numpy(obs)[None])[0].numpy()


def play(preset: Preset, policy: nn.Module, content: nn.Module, seed: int, label: str,
         keep_frames: bool = False) -> Episode:
    """A greedy episode of ``policy`` from the evaluation start of ``seed``; L_content against ``content``."""
    game = make_game(preset)
    obs = game.reset_for_evaluation(seed)
    episode = Episode(label, seed, positions=[_position(game)])
    while not game.done:
        q, qc = _q(policy, obs), _q(content, obs)
        episode.q_policy.append(q)
        episode.q_content.append(qc)
        episode.l_content.append(float(np.linalg.norm(q - qc)))
        if keep_frames:
            episode.frames.append(game.frame())
        action = int(q.argmax())
        obs = game.step(action)
        episode.actions.append(action)
        episode.positions.append(_position(game))
    if keep_frames:
        episode.frames.append(game.frame())
    episode.won, episode.steps = bool(game.won), game.steps
    return episode


def style_step(net: nn.Module, anchor: torch.Tensor, preset: Preset, style_norm: str = "unsquared") -> float:
    """The L-BFGS-B step on ||w - w_S|| (or its square) over ``net``'s weights; sets them, returns L_style."""
    params = list(net.parameters())
    bounds = preset.lbfgs_bounds

    def objective(w: torch.Tensor) -> tuple[float, torch.Tensor]:
        delta = w - anchor
        norm = torch.linalg.vector_norm(delta)
        if style_norm == "squared":
            return float(norm) ** 2, 2.0 * delta
        return float(norm), delta / norm if float(norm) > 0 else torch.zeros_like(delta)

    lower = anchor - bounds if bounds is not None else None
    upper = anchor + bounds if bounds is not None else None
    result = lbfgsb(objective, flat_weights(net), preset.lbfgs_iterations, preset.lbfgs_memory, preset.lbfgs_step,
                    lower, upper)
    with torch.no_grad():
        torch.nn.utils.vector_to_parameters(result.x, params)
    return float(torch.linalg.vector_norm(result.x - anchor))


def state_bank(preset: Preset, content: nn.Module, seed: int) -> list[np.ndarray]:
    """Observations of ``npst_bank_episodes`` epsilon-greedy Content episodes from seeded random starts."""
    rng = np.random.default_rng([seed, 9])
    game = make_game(preset)
    bank = []
    for _ in range(preset.npst_bank_episodes):
        obs = game.reset_random(rng)
        while not game.done:
            bank.append(obs)
            action = int(rng.integers(game.n_actions)) if rng.random() < preset.npst_bank_epsilon \
                else int(_q(content, obs).argmax())
            obs = game.step(action)
    return bank


def npst_run(preset: Preset, content: nn.Module, style: nn.Module, seed: int, label: str = "NPST",
             keep_frames: bool = False, style_norm: str = "unsquared") -> tuple[Episode, nn.Module]:
    """Algorithm 8 from the evaluation start of ``seed``; returns the run's episode and the final G."""
    began = time.perf_counter()
    torch.manual_seed(seed)
    rng = np.random.default_rng([seed, 8])
    generated = copy.deepcopy(style)
    generated.train()
    anchor = flat_weights(style)
    optimiser = torch.optim.Adam(generated.parameters(), lr=preset.npst_lr)
    game = make_game(preset)
    visited: list[np.ndarray] = []
    bank = state_bank(preset, content, seed)
    episode = Episode(label, seed)
    for _ in range(preset.npst_episodes):
        obs = game.reset_for_evaluation(seed)
        episode.positions.append(_position(game))
        while not game.done:
            q, qc = _q(generated, obs), _q(content, obs)
            episode.q_policy.append(q)
            episode.q_content.append(qc)
            episode.l_content.append(float(np.linalg.norm(q - qc)))
            episode.l_style.append(float(torch.linalg.vector_norm(flat_weights(generated) - anchor)))
            if keep_frames:
                episode.frames.append(game.frame())
            action = int(q.argmax())
            visited.append(obs)
            next_obs = game.step(action)
            episode.actions.append(action)
            episode.positions.append(_position(game))
            # content step: one back-propagation step towards q_C on a batch of the run's and the bank's states
            rest = preset.npst_batch - 1
            n_bank = int(rest * preset.npst_bank_share) if bank else 0
            from_run = rng.integers(len(visited), size=rest - n_bank)
            from_bank: np.ndarray | list[int] = rng.integers(len(bank), size=n_bank) if bank else []
            batch = torch.from_numpy(np.stack([visited[-1], *(visited[i] for i in from_run),
                                               *(bank[i] for i in from_bank)]))
            with torch.no_grad():
                target = content(batch)
            loss = nn.functional.mse_loss(generated(batch), target)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            # style step: L-BFGS-B on ||w_G - w_S||
            episode.l_style_final = style_step(generated, anchor, preset, style_norm)
            obs = next_obs
        if keep_frames:
            episode.frames.append(game.frame())
        episode.won, episode.steps = bool(game.won), game.steps
    generated.eval()
    episode.seconds = time.perf_counter() - began
    return episode, generated
