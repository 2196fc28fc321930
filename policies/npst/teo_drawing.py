"""The grid-world drawn by the simulated TEO: a board of cells on the paint wall, traced by the brush.

The thesis ran the grid-world on the real TEO, its end effector drawing the 16 x 16 grid on a screen.
Here the board is a square of ``rows`` x ``columns`` cells in the wall's plane (``x = plane_x``, where
the paint mode's wall is), inside the right arm's reach. Rows count from the top and columns from the
robot's left (+y) as it faces the wall, like the game's frames.

A cell path ``[(row, col), ...]`` becomes joint waypoints of TEO's right-arm chain (the two trunk
joints and the six arm joints) through the project's :class:`service.robots.ik.DifferentialIK`, run to
convergence on each cell centre in turn, starting from the searched-joint posture of TEO's mental
simulator whose tool comes nearest the board's centre. The brush approaches the first cell from
``lift`` in front of the wall and leaves the last one the same way (a pen put down and lifted), and the
:class:`policies.cgda.motion.JointMotion` (the daemon's Ruckig :class:`WaypointStepper`) executes the
waypoints in MuJoCo. What was drawn is then measured from the simulated tool position: the cells the
brush passed over while within ``contact_tolerance`` of the wall, the largest distance of the settled
brush from each intended centre, and the largest distance (in the wall's plane) of the touching brush
from the intended polyline.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from policies.cgda.motion import JointMotion, MotionLimits
from policies.config_fields import bounded
from service.config import IkConfig, JointLimits, read_yaml
from service.config_schema import ConfigError, build
from service.robots.ik import DifferentialIK
from service.robots.teo import JOINT_NAMES, TeoBackend, TeoConfig, TeoMentalSimulator

Cell = tuple[int, int]

CHAIN = tuple(name for name in JOINT_NAMES if name.startswith(("trunk", "r_")))
"""The joints between the world and the brush, in the model's order (what the IK drives)."""


@dataclass
class TeoBoardConfig:
    """The board on TEO's wall. The defaults: the thesis' 16 x 16 grid, 2 cm cells (ours, a 32 cm
    square that the right arm reaches with the trunk nearly still)."""

    rows: int = bounded(16, min=1, max=256)
    columns: int = bounded(16, min=1, max=256)
    cell_size: float = bounded(0.02, min=1e-3, max=1.0)
    """Side of one square cell (m)."""
    centre: list[float] = bounded(default_factory=lambda: [0.6, -0.45, 0.5], length=3, min=-10.0, max=10.0)
    """The board's centre (m, world frame); its x is the wall's plane (the paint wall's ``plane_x``)."""
    lift: float = bounded(0.05, min=0.0, max=1.0)
    """How far in front of the wall the brush comes to the first cell and leaves the last (m)."""
    contact_tolerance: float = bounded(0.01, min=1e-4, max=0.1)
    """The brush draws while it is this close to the wall's plane (m)."""
    ik_period_s: float = bounded(0.01, min=1e-4, max=0.1)
    """Period of the IK's steps toward a cell centre (its velocity limits apply per period)."""
    ik_max_steps: int = bounded(2000, min=1, max=1_000_000)
    ik_tolerance: float = bounded(2e-4, min=1e-7, max=0.01)
    """The IK's solution counts once the brush is this close to the cell centre (m)."""
    ik: IkConfig = field(default_factory=lambda: IkConfig(orientation_weight=0.0))
    """No orientation hold: the brush's tip is what draws, whatever way the brush points."""

    def __post_init__(self) -> None:
        if len(self.centre) != 3:
            raise ValueError(f"board centre must have 3 numbers, got {self.centre}")
        if self.rows < 1 or self.columns < 1 or self.cell_size <= 0.0:
            raise ValueError(f"the board needs at least one cell of positive size, got {self.rows} x "
                             f"{self.columns} cells of {self.cell_size} m")


@dataclass(frozen=True)
class Drawing:
    """What TEO drew for one cell path."""

    intended: list[Cell]
    """The path asked for, with consecutive repeats (a move into the grid's edge) merged."""
    measured: list[Cell]
    """The cells the brush passed over while touching the wall, in order, consecutive repeats merged."""
    max_centre_error: float
    """Largest distance (m) from the settled brush to the centre of the cell it was sent to."""
    max_path_deviation: float
    """Largest distance (m), in the wall's plane, from the touching brush to the polyline through the
    intended centres."""
    simulated_s: float
    """Simulated time of the whole drawing (approach and lift included)."""
    wall_s: float
    """Wall-clock time of solving and simulating it."""
    tool_points: np.ndarray
    """(steps, 3) the brush tip after every physics step."""
    touching: np.ndarray
    """(steps,) bool: whether the brush was within ``contact_tolerance`` of the wall at that step."""

    @property
    def matches(self) -> bool:
        return self.measured == self.intended


def _merge_repeats(cells: list[Cell]) -> list[Cell]:
    merged: list[Cell] = []
    for cell in cells:
        if not merged or merged[-1] != cell:
            merged.append(cell)
    return merged


def _distance_to_polyline(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """(K,) distance of each point (K, D) to the nearest segment between consecutive ``vertices`` (M, D)."""
    if len(vertices) == 1:
        return np.linalg.norm(points - vertices[0], axis=1)
    starts, ends = vertices[:-1], vertices[1:]
    direction = ends - starts
    length2 = np.maximum(np.einsum("sj,sj->s", direction, direction), 1e-18)
    along = np.clip(np.einsum("ksj,sj->ks", points[:, None, :] - starts[None], direction) / length2, 0.0, 1.0)
    nearest = starts[None] + along[..., None] * direction[None]
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


def load_board_config(path: str | Path, rows: int, columns: int) -> TeoBoardConfig:
    """The board of a YAML file (``config/teo-board.yaml``'s keys, every one optional) sized
    ``rows`` x ``columns``, the grid game's; a file that names another size is an error."""
    data = read_yaml(path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the board config must be a mapping, got {type(data).__name__}")
    for key, wanted in (("rows", rows), ("columns", columns)):
        if key in data and data[key] != wanted:
            raise ConfigError(f"{path}: board {key} is {data[key]}, but the grid game has {wanted}; "
                              f"leave {key} out (the game's size is used)")
    return build(TeoBoardConfig, {**data, "rows": rows, "columns": columns}, "board")


class TeoBoard:
    """The board's geometry: cells to wall points and wall points back to cells."""

    def __init__(self, config: TeoBoardConfig | None = None) -> None:
        self.config = config or TeoBoardConfig()
        c = self.config
        self.centre = np.asarray(c.centre, dtype=float)
        # Top-left corner as the robot sees it: highest z, largest y (the robot's left).
        self.top = self.centre[2] + c.rows * c.cell_size / 2
        self.left = self.centre[1] + c.columns * c.cell_size / 2

    def check(self, cells: list[Cell]) -> None:
        c = self.config
        if not cells:
            raise ValueError("the cell path is empty")
        for cell in cells:
            if len(cell) != 2 or not (0 <= int(cell[0]) < c.rows and 0 <= int(cell[1]) < c.columns):
                raise ValueError(f"cell {tuple(cell)} leaves the {c.rows} x {c.columns} board "
                                 f"(rows 0..{c.rows - 1}, columns 0..{c.columns - 1})")

    def point(self, cell: Cell) -> np.ndarray:
        """The centre of ``cell`` (row, col) on the wall (m, world frame)."""
        row, col = cell
        size = self.config.cell_size
        return np.array([self.centre[0], self.left - (col + 0.5) * size, self.top - (row + 0.5) * size])

    def cell_at(self, point: np.ndarray) -> Cell | None:
        """The cell the wall point ``point`` lies over (its x ignored), or None off the board."""
        size = self.config.cell_size
        row = int(np.floor((self.top - point[2]) / size))
        col = int(np.floor((self.left - point[1]) / size))
        if 0 <= row < self.config.rows and 0 <= col < self.config.columns:
            return row, col
        return None

    def grid_lines(self) -> list[np.ndarray]:
        """The cells' borders as (2, 3) segments on the wall, for drawing the board."""
        c = self.config
        right = self.left - c.columns * c.cell_size
        bottom = self.top - c.rows * c.cell_size
        x = self.centre[0]
        lines = [np.array([[x, self.left, z], [x, right, z]]) for z in self.top - np.arange(c.rows + 1) * c.cell_size]
        lines += [np.array([[x, y, self.top], [x, y, bottom]]) for y in self.left - np.arange(c.columns + 1) * c.cell_size]
        return lines


class TeoDrawer:
    """Draws cell paths on the board with the simulated TEO (one :class:`TeoBackend`, reused)."""

    def __init__(self, config: TeoBoardConfig | None = None, teo_config: TeoConfig | None = None) -> None:
        self.board = TeoBoard(config)
        self.config = self.board.config
        self.teo = TeoBackend(teo_config)
        teo = self.teo
        self.indices = [JOINT_NAMES.index(name) for name in CHAIN]
        limits = teo.config.limits
        pick = self.indices
        self._joint_limits = JointLimits(
            lower=[limits.lower[i] for i in pick], upper=[limits.upper[i] for i in pick],
            max_velocity=[limits.max_velocity[i] for i in pick],
            max_acceleration=[limits.max_acceleration[i] for i in pick],
            max_jerk=[limits.max_jerk[i] for i in pick])
        self._site = teo.model.site("r_tool").id
        self._kinematics = mujoco.MjData(teo.model)
        self._chain_qpos = np.array([teo.model.joint(name).qposadr[0] for name in CHAIN])
        self.home = self._home_posture(teo)

    def _home_posture(self, teo: TeoBackend) -> np.ndarray:
        """The chain's posture from TEO's mental simulator: of its searched-joint grid, the one whose
        tool comes nearest the board's centre (the other joints at zero)."""
        simulator = TeoMentalSimulator(teo.config, teo.model)
        tools, joints = simulator.workspace_samples(5.0)
        best = joints[int(np.argmin(np.linalg.norm(tools - self.board.centre, axis=1)))]
        home = np.zeros(len(CHAIN))
        for name, value in zip(teo.config.search_joints, best):
            home[CHAIN.index(name)] = value
        return home

    def _tool_at(self, chain_q: np.ndarray) -> np.ndarray:
        data = self._kinematics
        data.qpos[:] = 0.0
        data.qpos[self._chain_qpos] = chain_q
        mujoco.mj_kinematics(self.teo.model, data)
        return data.site_xpos[self._site].copy()

    def waypoints(self, targets: list[np.ndarray]) -> list[np.ndarray]:
        """Chain joint waypoints that put the brush on each of ``targets`` (m), solved in order, each
        from the last one's solution; a target the IK cannot reach raises ValueError."""
        c = self.config
        ik = DifferentialIK(self.teo.model, self._site, self._joint_limits, c.ik, c.ik_period_s, self.home)
        solutions = []
        for target in targets:
            for _ in range(c.ik_max_steps):
                q = ik.step(target)
                if np.linalg.norm(self._tool_at(q) - target) <= c.ik_tolerance:
                    break
            else:
                raise ValueError(f"TEO's brush cannot reach {np.round(target, 3).tolist()} "
                                 f"(IK still {np.linalg.norm(self._tool_at(q) - target) * 1000:.1f} mm off)")
            solutions.append(q)
        return solutions

    def draw(self, cells: list[Cell]) -> Drawing:
        """Draw ``cells`` (row, col) from TEO at rest (arms down) and measure what the brush drew."""
        self.board.check(cells)
        began = time.perf_counter()
        intended = _merge_repeats([(int(r), int(c)) for r, c in cells])
        centres = [self.board.point(cell) for cell in intended]
        back = np.array([-self.config.lift, 0.0, 0.0])
        waypoints = self.waypoints([centres[0] + back, *centres, centres[-1] + back])

        teo = self.teo
        teo.reset(np.zeros(teo.joint_count))
        limits = teo.config.limits
        lower = np.asarray(limits.lower)[self.indices]
        upper = np.asarray(limits.upper)[self.indices]
        motion = JointMotion(teo, self.indices, MotionLimits.of(limits, self.indices), lower, upper)
        motion.hold(np.zeros(teo.joint_count))
        paths, settled, simulated = [], [], 0.0
        for waypoint in waypoints:
            result = motion.move(waypoint)
            paths.append(result.tool_points)
            settled.append(teo.tool_position())
            simulated += result.duration_s
        points = np.concatenate(paths)
        touching = np.abs(points[:, 0] - self.board.centre[0]) <= self.config.contact_tolerance
        measured = _merge_repeats([cell for cell in (self.board.cell_at(p) for p in points[touching])
                                   if cell is not None])
        centre_errors = [np.linalg.norm(s - c) for s, c in zip(settled[1:-1], centres)]
        # In the wall's plane: how far the drawn line strays across the board (the approach and the lift
        # are off the plane by design).
        on_wall = points[touching][:, 1:]
        deviation = _distance_to_polyline(on_wall, np.array(centres)[:, 1:]) if touching.any() else np.zeros(1)
        return Drawing(intended=intended, measured=measured, max_centre_error=float(max(centre_errors)),
                       max_path_deviation=float(deviation.max()), simulated_s=simulated,
                       wall_s=time.perf_counter() - began, tool_points=points, touching=touching)
