"""The two games: catch-ball (Table 11) and the grid-world (Table 12), with rendered frames.

Both expose the same small interface: ``reset(start)`` and ``step(action)`` return the observation
(the last ``preset.frames`` frames stacked, float32 ``(frames, rows, cols)``); ``done``, ``won`` and
``steps`` describe the episode; ``history`` holds the last three positions that the style's latent
states use (the start position repeated at the reset).

- **Catch-ball.** A ball drops one row per step from the top row of a ``width`` x ``height`` board; a
  paddle ``paddle_width`` cells wide on the bottom row moves left, stays or moves right. The episode
  ends when the ball reaches the bottom row: won if the paddle is under it. Actions 0 left, 1 stay,
  2 right; the paddle's position is its centre column, kept on the board.
- **Grid-world.** One cell moves up, down, left or right (actions 0-3) on a ``width`` x ``height``
  grid, rows counted from the top; the episode ends on the target cell (won) or after ``max_steps``.
  From the default start, (8, 0) "on the left", the target (4, 12) is 16 steps away.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from policies.npst.presets import Preset

CATCH_ACTIONS = ("left", "stay", "right")
GRID_ACTIONS = ("up", "down", "left", "right")


@dataclass(frozen=True)
class CatchStart:
    ball_column: int
    paddle: int


@dataclass(frozen=True)
class GridStart:
    row: int
    column: int


StartT = TypeVar("StartT", CatchStart, GridStart)


class _Game(Generic[StartT]):
    n_actions: int

    def __init__(self, preset: Preset) -> None:
        self.preset = preset
        self.frames: list[np.ndarray] = []
        self.done = False
        self.won = False
        self.steps = 0
        self.history: list[int] = []

    def _board(self) -> np.ndarray:
        raise NotImplementedError

    def random_start(self, rng: np.random.Generator) -> StartT:
        raise NotImplementedError

    def evaluation_start(self, seed: int) -> StartT:
        raise NotImplementedError

    def reset(self, start: StartT) -> np.ndarray:
        raise NotImplementedError

    # A start only fits its own game: these two pair them, for callers that hold either game.
    def reset_random(self, rng: np.random.Generator) -> np.ndarray:
        """``reset`` from a random start (as :meth:`random_start` draws it)."""
        return self.reset(self.random_start(rng))

    def reset_for_evaluation(self, seed: int) -> np.ndarray:
        """``reset`` from the evaluation start of ``seed``."""
        return self.reset(self.evaluation_start(seed))

    def frame(self) -> np.ndarray:
        """The current frame: each cell ``cell_px`` (rows, columns) pixels (float32, 0 or 1)."""
        board = self._board()
        px = tuple(self.preset.cell_px)
        return np.kron(board, np.ones(px, np.float32)) if px != (1, 1) else board

    def observation(self) -> np.ndarray:
        return np.stack(self.frames[-self.preset.frames:])

    def _push(self, position: int, reset: bool = False) -> np.ndarray:
        self.history = [position] * 3 if reset else [*self.history[1:], position]
        frame = self.frame()
        self.frames = [frame] * self.preset.frames if reset else [*self.frames[1 - self.preset.frames:], frame]
        if self.preset.frames == 1:
            self.frames = [frame]
        return self.observation()


class CatchGame(_Game[CatchStart]):
    n_actions = 3

    def __init__(self, preset: Preset) -> None:
        super().__init__(preset)
        self.half = preset.paddle_width // 2
        self.ball = (0, 0)  # (column, row)
        self.paddle = self.half

    def random_start(self, rng: np.random.Generator) -> CatchStart:
        return CatchStart(int(rng.integers(self.preset.width)),
                          int(rng.integers(self.half, self.preset.width - self.half)))

    def evaluation_start(self, seed: int) -> CatchStart:
        """Paddle on the left, the ball from a seeded column in the right half (the same for every row)."""
        rng = np.random.default_rng([seed, 13])
        return CatchStart(int(rng.integers(self.preset.width // 2, self.preset.width)), self.half)

    def reset(self, start: CatchStart) -> np.ndarray:
        self.ball = (start.ball_column, 0)
        self.paddle = int(np.clip(start.paddle, self.half, self.preset.width - 1 - self.half))
        self.done, self.won, self.steps = False, False, 0
        return self._push(self.paddle, reset=True)

    def aligned(self) -> bool:
        return abs(self.ball[0] - self.paddle) <= self.half

    def step(self, action: int) -> np.ndarray:
        if self.done:
            raise RuntimeError("step() after the episode ended; reset() first")
        self.paddle = int(np.clip(self.paddle + int(action) - 1, self.half, self.preset.width - 1 - self.half))
        self.ball = (self.ball[0], self.ball[1] + 1)
        self.steps += 1
        if self.ball[1] >= self.preset.height - 1:
            self.done, self.won = True, self.aligned()
        return self._push(self.paddle)

    def _board(self) -> np.ndarray:
        board = np.zeros((self.preset.height, self.preset.width), np.float32)
        board[self.ball[1], self.ball[0]] = 1.0
        board[-1, self.paddle - self.half:self.paddle + self.half + 1] = 1.0
        return board


class GridWorld(_Game[GridStart]):
    n_actions = 4
    MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))

    def __init__(self, preset: Preset) -> None:
        super().__init__(preset)
        self.target = tuple(preset.grid_target)
        self.position = tuple(preset.grid_start)

    def random_start(self, rng: np.random.Generator) -> GridStart:
        while True:
            start = GridStart(int(rng.integers(self.preset.height)), int(rng.integers(self.preset.width)))
            if (start.row, start.column) != self.target:
                return start

    def evaluation_start(self, seed: int) -> GridStart:
        return GridStart(*self.preset.grid_start)

    def reset(self, start: GridStart) -> np.ndarray:
        self.position = (start.row, start.column)
        self.done, self.won, self.steps = False, False, 0
        return self._push(self.position[0], reset=True)

    def step(self, action: int) -> np.ndarray:
        if self.done:
            raise RuntimeError("step() after the episode ended; reset() first")
        dr, dc = self.MOVES[int(action)]
        self.position = (int(np.clip(self.position[0] + dr, 0, self.preset.height - 1)),
                         int(np.clip(self.position[1] + dc, 0, self.preset.width - 1)))
        self.steps += 1
        if self.position == self.target:
            self.done, self.won = True, True
        elif self.steps >= self.preset.max_steps:
            self.done = True
        return self._push(self.position[0])

    def _board(self) -> np.ndarray:
        board = np.zeros((self.preset.height, self.preset.width), np.float32)
        board[self.position] = 1.0
        return board


def make_game(preset: Preset) -> CatchGame | GridWorld:
    return CatchGame(preset) if preset.task == "catch" else GridWorld(preset)
