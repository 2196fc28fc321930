"""Every hyperparameter of the discrete NPST, in one frozen dataclass, and the named presets.

One :class:`Preset` describes one task (``catch`` or ``grid``): the game, the demonstrations, deep
MaxEnt IRL, the DQN and Algorithm 8. ``thesis`` holds the thesis' values (Tables 11 and 12) where it
gives them and our choices where it does not (marked "ours"); ``fast`` is the same code with a small
Q-network, a larger learning rate and fewer epochs, so that a policy trains in minutes on one CPU
core (the thesis' lr 1e-6 over 1000 epochs hardly moves a DQN in that budget); ``quick`` is ``fast``
with fewer epochs again, for ``npst bench npst --quick`` (30-85 s of CPU per policy).

:func:`changes_from_thesis` lists every field a preset changes, so the bench can say which preset
produced each printed number and how it differs from the thesis.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

TASKS = ("catch", "grid")
POLICIES = ("content", "nervous", "fall")
STYLES = ("nervous", "fall")


@dataclass(frozen=True)
class Preset:
    name: str
    task: str
    # -- the game
    width: int = 10  # catch: columns; grid: 16
    height: int = 20  # catch: rows (the ball falls height - 1 steps; ours); grid: 16
    cell_px: tuple[int, int] = (4, 8)  # pixels per cell (rows, columns): 20 x 4 = 10 x 8 = 80 px (catch)
    frames: int = 4  # frames stacked into the Q-network's input
    paddle_width: int = 3  # catch (ours)
    max_steps: int = 50  # grid: episode cap
    grid_start: tuple[int, int] = (8, 0)  # grid (row, column): "on the left" (ours)
    grid_target: tuple[int, int] = (4, 12)  # grid: 16 steps from the start (ours)
    # -- demonstrations and deep MaxEnt IRL (Wulfmeier et al.)
    demonstrations: int = 5
    irl_gamma: float = 0.9
    irl_lr: float = 0.01
    irl_iterations: tuple[tuple[str, int], ...] = ()  # per policy; catch: content 5, styles 2; grid: 5 each
    irl_hidden: tuple[int, ...] = (32, 32)  # reward network over phi(s) (ours)
    irl_value_iterations: int = 100  # soft value iteration sweeps (gamma 0.9: 0.9^100 ~ 3e-5)
    style_reward_scale: float = 1.0  # the styles' normalised IRL rewards times this before the DQN (ours; see FAST_GRID)
    # -- DQN
    conv: tuple[tuple[int, int, int], ...] = ((32, 8, 4), (64, 4, 2), (64, 3, 1))  # (channels, kernel, stride)
    pool: int = 2  # max-pool after the first convolution (ceil mode: the last rows, the paddle's, stay in)
    conv_padding: int = 0  # zero padding of every convolution
    hidden: int = 512
    # the units after each convolution and the hidden layer: "relu" (Mnih et al.) or "leaky_relu" (slope 0.01,
    # ours): on the grid's one-hot board a ReLU network can die whole in training, every unit off for every
    # state, and its Q-values no longer depend on the state (docs/experiments.md)
    activation: str = "relu"
    gamma: float = 0.99
    lr: float = 1e-6
    batch_size: int = 32
    replay: int = 5_000
    exploration_epochs: int = 100  # episodes of random actions filling the replay before any update
    training_epochs: int = 1_000
    epsilon_start: float = 0.1
    epsilon_end: float = 1e-5
    target_sync: int = 0  # updates between target-network copies; 0: no target network (Keras-style DQN)
    double: bool = False  # double DQN target: the online network picks a', the target network values it (ours)
    updates_per_step: int = 1
    checkpoint_every: int = 100  # epochs
    # -- Algorithm 8 (NPST)
    npst_lr: float = 0.01  # Adam on L_content
    npst_batch: int = 100  # states per content step: the current one, then the run's visited states and a bank
    # of game states (ours: the thesis does not say where the batch comes from)
    npst_bank_episodes: int = 20  # the bank: episodes of Content from random starts, epsilon-greedy (ours)
    npst_bank_epsilon: float = 0.5
    npst_bank_share: float = 0.5  # share of the batch's other states drawn from the bank, the rest from the run (ours)
    lbfgs_iterations: int = 1  # internal L-BFGS-B iterations per environment step
    lbfgs_step: float = 1.0  # first-iteration step length in weight space (scipy: 1/||d||, i.e. 1)
    lbfgs_memory: int = 10
    lbfgs_bounds: float | None = None  # box |w - w_S| <= this per weight; None: unbounded (as the thesis)
    npst_runs: int = 10
    npst_episodes: int = 1  # N: environment episodes of one NPST run

    def __post_init__(self) -> None:
        if not 0.0 <= self.npst_bank_share <= 1.0:
            raise ValueError(f"npst_bank_share must be in [0, 1], got {self.npst_bank_share}")
        if self.npst_episodes < 1:
            raise ValueError(f"npst_episodes must be at least 1, got {self.npst_episodes}")

    @property
    def observation_shape(self) -> tuple[int, int, int]:
        return (self.frames, self.height * self.cell_px[0], self.width * self.cell_px[1])

    def iterations_for(self, policy: str) -> int:
        return int(dict(self.irl_iterations)[policy])

    def replace(self, **changes) -> Preset:
        return dataclasses.replace(self, **changes)


THESIS_CATCH = Preset(name="thesis", task="catch", irl_iterations=(("content", 5), ("nervous", 2), ("fall", 2)))
THESIS_GRID = Preset(
    name="thesis", task="grid", width=16, height=16, cell_px=(1, 1), frames=1,
    irl_iterations=(("content", 5), ("nervous", 5), ("fall", 5)),
    # Mnih's 8x8 stride-4 kernels leave nothing of a 16 x 16 board after the pooling: smaller kernels (ours)
    conv=((32, 4, 2), (64, 3, 1), (64, 3, 1)), pool=1,
    replay=50_000, epsilon_start=0.9, epsilon_end=0.01, training_epochs=5_000, lbfgs_iterations=10)

# fast: a Q-network sized for the board at one pixel per cell, Adam at 1e-3 with a target network, and
# fewer epochs. On the grid also gamma 0.9 and double DQN: with gamma 0.99 and the one reward at the
# target, the Q-values of neighbouring moves differ by 1 %, too little to learn in this budget
# (docs/experiments.md).
FAST_CHANGES = {
    "cell_px": (1, 1), "frames": 2, "conv": ((16, 3, 1), (32, 3, 2)), "pool": 1, "conv_padding": 1, "hidden": 128,
    "lr": 1e-3, "target_sync": 200, "epsilon_start": 0.5,
}
# Algorithm 8's style step: scipy's unit first step pulls G back faster than one Adam step at lr 0.01
# takes it away (about 3 in weight space on these networks), so G would act as S throughout. A shorter
# first step lets the content steps through at about the same L_style; the grid takes ten iterations
# per step, so each is shorter again (docs/experiments.md has the measured wins per step length).
# On catch-ball, with the fast policies, the fall style is strong enough that one episode of content steps
# at the thesis' lr 0.01 leaves G falling (0-10 % wins at any step length); lr 0.02 is the most wins that
# keeps G's L_content clearly under the style's (docs/experiments.md).
# A quarter of the content batch from the bank (half on the grid): more wins in both catch-ball NPST rows on
# policy seeds 1-2 and NPST seeds 100-129; a batch from the bank alone or from the run alone won 3 and 4 of
# the 60 fall runs (docs/experiments.md).
# Four episodes of Algorithm 8 instead of the thesis' one (ours): one episode of content steps teaches G Content's
# prevailing move, not where to stop; on 90 runs never used before (policy seeds 0-2, NPST seeds 200-229) four won
# 80 / 77 against one's 69 / 37 (nervous / fall), L_content under the style's in both (docs/experiments.md).
FAST_CATCH = THESIS_CATCH.replace(name="fast", training_epochs=1_000, lbfgs_step=0.02, npst_lr=0.02,
                                  npst_bank_share=0.25, npst_episodes=4, **FAST_CHANGES)
# On the grid the styles earn their reward on nearly every step, Content once, at the target: their
# Q-values are about 1 / (1 - gamma) = 10 against Content's 0.2 at the start, and one episode of content
# steps from G = S could not bring G's down to Content's scale, let alone to its 0.02 gaps between
# moves (0 % wins). The styles' rewards times 1 - gamma put a reward earned on every step on Content's
# scale (docs/experiments.md). Content's moves then differ by a few hundredths in Q, and one episode
# of content steps at lr 0.01 leaves G's argmax off Content's: lr 0.05, chosen on NPST seeds 100-109.
# Leaky units: with ReLU, 3 of 7 Content seeds (1, 4 and 6 of 0-6) died whole in training, every unit off
# for every board, and never reached the target (docs/experiments.md).
FAST_GRID = THESIS_GRID.replace(name="fast", training_epochs=800, exploration_epochs=50, **{
    **FAST_CHANGES, "epsilon_start": 0.9, "conv": ((16, 3, 2),), "hidden": 64, "lr": 3e-3, "gamma": 0.9,
    "double": True, "activation": "leaky_relu", "lbfgs_step": 0.03, "style_reward_scale": 0.1, "npst_lr": 0.05})
# quick keeps the Algorithm 8 steps chosen with its own, less trained policies
QUICK_CATCH = FAST_CATCH.replace(name="quick", training_epochs=300, exploration_epochs=30, npst_lr=0.01,
                                 lbfgs_step=0.05, npst_bank_share=0.5, npst_episodes=1)
QUICK_GRID = FAST_GRID.replace(name="quick", training_epochs=225, exploration_epochs=30)

PRESETS = {("thesis", "catch"): THESIS_CATCH, ("thesis", "grid"): THESIS_GRID,
           ("fast", "catch"): FAST_CATCH, ("fast", "grid"): FAST_GRID,
           ("quick", "catch"): QUICK_CATCH, ("quick", "grid"): QUICK_GRID}


def get_preset(name: str, task: str) -> Preset:
    if task not in TASKS:
        raise ValueError(f"unknown task {task!r}; choose from {', '.join(TASKS)}")
    try:
        return PRESETS[(name, task)]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; choose from thesis, fast, quick") from None


def changes_from_thesis(preset: Preset) -> dict[str, tuple]:
    """Fields where ``preset`` differs from the thesis preset of its task: {field: (thesis, ours)}."""
    thesis = PRESETS[("thesis", preset.task)]
    return {f.name: (getattr(thesis, f.name), getattr(preset, f.name)) for f in dataclasses.fields(Preset)
            if f.name != "name" and getattr(thesis, f.name) != getattr(preset, f.name)}
