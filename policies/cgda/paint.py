"""The paint task: a wall of cells in front of the robot; the feature is the painted percentage.

Cells are indexed row-major from the top left as the robot sees the wall (row 0 is the highest,
column 0 the nearest the robot's mid-plane). A cell is painted the first time the tool comes strictly within
``threshold`` of its centre (strictly: the default threshold equals the vertical spacing of the
centres, so a tool on one centre does not also paint the cells above and below it); the wall remembers who painted each cell (the robot or the collaborator),
and a cell already painted by anyone stays with its first painter.

:class:`PaintWall` is the task model (pure: states in, states out) used by mental executions;
:class:`LiveWall` is the executed environment's one mutable wall that perception reads.
"""

from __future__ import annotations

import numpy as np

from policies.cgda.config import PaintConfig
from policies.cgda.generalization import GeneralizedAction, linear_action

UNPAINTED, ROBOT, COLLABORATOR = 0, 1, 2
PAINTERS = {UNPAINTED: "none", ROBOT: "robot", COLLABORATOR: "collaborator"}


class PaintWall:
    """Geometry of the wall and the pure state transitions of painting it."""

    feature_count = 1

    def __init__(self, config: PaintConfig | None = None) -> None:
        self.config = config or PaintConfig()
        c = self.config
        self.rows, self.columns = len(c.centres_z), len(c.centres_y)
        self.centres = np.array([[c.plane_x, y, z] for z in c.centres_z for y in c.centres_y], dtype=float)
        self._threshold2 = (c.threshold - 1e-9) ** 2  # strictly within, whatever the rounding of the centres

    @property
    def cell_count(self) -> int:
        return len(self.centres)

    def empty(self) -> np.ndarray:
        return np.zeros(self.cell_count, dtype=np.int8)

    def cells_near(self, points: np.ndarray) -> np.ndarray:
        """(cells,) bool: which cells some point of ``points`` (K, 3) comes within the threshold of."""
        points = np.atleast_2d(points)
        if not self.config.along_path:
            points = points[-1:]
        diff = points[:, None, :] - self.centres[None, :, :]
        return np.any(np.einsum("kcj,kcj->kc", diff, diff) < self._threshold2, axis=0)

    def advance(self, state: np.ndarray, tool_points: np.ndarray, painter: int = ROBOT) -> np.ndarray:
        """The wall after the tool passed through ``tool_points`` (``state`` is not modified)."""
        new = self.cells_near(tool_points) & (state == UNPAINTED)
        if not new.any():
            return state
        out = state.copy()
        out[new] = painter
        return out

    def mark(self, state: np.ndarray, cells: list[int], painter: int = COLLABORATOR) -> np.ndarray:
        """The wall after ``painter`` painted ``cells`` (cells already painted keep their painter)."""
        out = state.copy()
        for cell in cells:
            if not 0 <= int(cell) < self.cell_count:
                raise ValueError(f"cell {cell} is not on the wall (0..{self.cell_count - 1})")
            if out[int(cell)] == UNPAINTED:
                out[int(cell)] = painter
        return out

    def features(self, state: np.ndarray) -> np.ndarray:
        return np.array([100.0 * np.count_nonzero(state) / self.cell_count])

    def painted_percentage(self, state: np.ndarray) -> float:
        return float(self.features(state)[0])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The box the task happens in: the cells' extent on the wall plane."""
        c = self.config
        half = np.array([0.0, c.cell_width / 2, c.cell_height / 2])
        return self.centres.min(axis=0) - half, self.centres.max(axis=0) + half

    def action(self) -> GeneralizedAction:
        """The generalized paint action: 0 % to 100 %, one cell per goal."""
        return linear_action([0.0], [100.0], self.cell_count)

    def unreachable(self, tool_positions: np.ndarray) -> list[int]:
        """Cells that none of ``tool_positions`` (reachable tool positions, K x 3) can paint."""
        reachable = np.zeros(self.cell_count, dtype=bool)
        for chunk in np.array_split(np.atleast_2d(tool_positions), max(1, len(tool_positions) // 4096)):
            diff = chunk[:, None, :] - self.centres[None, :, :]
            reachable |= np.any(np.einsum("kcj,kcj->kc", diff, diff) < self._threshold2, axis=0)
        return [int(i) for i in np.flatnonzero(~reachable)]


class LiveWall:
    """The executed environment's wall: painted by the robot's real tool path and by the collaborator."""

    def __init__(self, wall: PaintWall) -> None:
        self.wall = wall
        self.state = wall.empty()

    def reset(self) -> None:
        self.state = self.wall.empty()

    def paint_with_tool(self, tool_points: np.ndarray) -> list[int]:
        before = self.state
        self.state = self.wall.advance(before, tool_points, ROBOT)
        return [int(i) for i in np.flatnonzero(self.state != before)]

    def mark_collaborator(self, cells: list[int]) -> list[int]:
        before = self.state
        self.state = self.wall.mark(before, cells, COLLABORATOR)
        return [int(i) for i in np.flatnonzero(self.state != before)]

    def snapshot(self) -> np.ndarray:
        return self.state.copy()

    def owners(self) -> list[str]:
        return [PAINTERS[int(v)] for v in self.state]

    def features(self) -> np.ndarray:
        return self.wall.features(self.state)

    def painted_percentage(self) -> float:
        return self.wall.painted_percentage(self.state)
