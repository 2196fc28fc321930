"""The iron task (thesis Table 10): TEO descends to the board, presses at about 30 N and ascends.

The task's state is a vector ``[x, y, z, Fz, board_x, board_y, board_z]``: the sole's position and
the pressing force after the last motion, and where the board's contact surface (its top plus the
sole's radius) is centred. The features are ``[x, y, z, Fz / force_scale]`` so that every distance
(fitness, DTW, localization) is the thesis' sqrt(dx^2 + dy^2 + dz^2 + (dFz / 300)^2).

The mental model of pressing is quasi-static: a commanded sole position ``depth`` below the contact
surface (the board is a block down to the floor, entered from above; a move into its side is forbidden)
leaves the sole on the surface, slid sideways as the servos give way, and presses with ``depth / c(x, y)``, where ``c`` is
the arm's vertical compliance under its position servos (``TeoMentalSimulator.vertical_compliance``),
sampled over the board and fitted by quadratics in x and y. The executed
world (:class:`IronWorld`) reads the real MuJoCo contact instead: the sole's position and the wrist
force sensor.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Protocol, cast

import numpy as np

from policies.cgda.config import IronConfig, OetConfig, OptimizerConfig, StopConfig
from policies.cgda.demonstrations import FORCE_STREAM, RIGHT_ARM_STREAM, demonstration_files, read_stream
from policies.cgda.features import FeatureTrajectory
from policies.cgda.generalization import GeneralizedAction, action_from_goals
from policies.cgda.motion import JointMotion, JointRobot, MotionResult
from policies.cgda.world import ExecutedWorld

STATE_SIZE = 7


class CompliancePlane:
    """The arm's answer to a vertical push over the board, as quadratics in the tool's x and y:
    ``c(x, y)`` the vertical compliance [m/N] and ``slide(x, y)`` how far the tool moves sideways per
    metre it is pushed up (the servos give way sideways too; the sole glides)."""

    def __init__(self, coefficients: np.ndarray) -> None:
        self.coefficients = np.asarray(coefficients, dtype=float).reshape(6, 3)

    @staticmethod
    def _terms(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.stack([np.ones_like(x), x, y, x * x, x * y, y * y], axis=-1)

    @classmethod
    def fit(cls, simulator, height: float, centre: np.ndarray, half_size: np.ndarray, grid_deg: float,
            band: float = 0.03) -> CompliancePlane:
        """Sample the simulator's joint grid where the tool is within ``band`` of ``height`` over the
        board (widened to twice its half size), and fit the quadratics there."""
        points, joints = simulator.workspace_samples(grid_deg)
        near = ((np.abs(points[:, 2] - height) < band) & (np.abs(points[:, 0] - centre[0]) < 2 * half_size[0])
                & (np.abs(points[:, 1] - centre[1]) < 2 * half_size[1]))
        if np.count_nonzero(near) < 6:
            raise ValueError("the arm cannot reach the board's height: too few samples to fit its compliance")
        columns = np.array([simulator.vertical_compliance(q) for q in joints[near]])
        targets = np.column_stack([columns[:, 2], columns[:, 0] / columns[:, 2], columns[:, 1] / columns[:, 2]])
        coefficients, *_ = np.linalg.lstsq(cls._terms(points[near, 0], points[near, 1]), targets, rcond=None)
        return cls(coefficients)

    def __call__(self, x: float, y: float) -> tuple[float, np.ndarray]:
        """(vertical compliance, sideways slide per metre up) at the tool position x, y."""
        # The same six terms as _terms, built from floats (this runs once per mental press).
        x, y = float(x), float(y)
        c, sx, sy = (np.array([1.0, x, y, x * x, x * y, y * y]) @ self.coefficients).tolist()
        return max(1e-6, c), np.array([sx, sy])  # never an infinitely stiff arm, wherever the fit dips


class IronTask:
    feature_count = 4

    def __init__(self, config: IronConfig, board_centre: np.ndarray, board_half_size: np.ndarray,
                 sole_radius: float, compliance: Callable[[float, float], tuple[float, np.ndarray]]) -> None:
        self.config = config
        self.surface = np.asarray(board_centre, dtype=float) + [0.0, 0.0, sole_radius]
        # The sole's centre is over the board while within its radius of the edge.
        self.half_size = np.asarray(board_half_size, dtype=float) + sole_radius
        self.compliance = compliance

    @classmethod
    def for_teo(cls, config: IronConfig, teo_config, simulator) -> IronTask:
        """The task on TEO's iron scene (``teo_config.scene == 'iron'``), its compliance from ``simulator``."""
        scene = teo_config.iron
        centre = np.asarray(scene.board_centre, dtype=float)
        half = np.asarray(scene.board_half_size, dtype=float)
        plane = CompliancePlane.fit(simulator, centre[2] + scene.sole_radius, centre, half, config.compliance_grid_deg)
        return cls(config, centre, half, scene.sole_radius, plane)

    # -- the TaskModel interface ----------------------------------------------------------------------

    def empty(self) -> np.ndarray:
        state = np.full(STATE_SIZE, np.nan)
        state[4:] = self.surface
        return state

    def state(self, tool: list[float] | np.ndarray, force: float, surface: np.ndarray | None = None) -> np.ndarray:
        out = np.empty(STATE_SIZE)
        out[:3] = tool
        out[3] = force
        out[4:] = self.surface if surface is None else surface
        return out

    def features(self, state: np.ndarray) -> np.ndarray:
        """[x, y, z, Fz / force_scale], the position relative to where the board was built: when the
        board is moved, the action moves with it."""
        out = np.array(state[:4], dtype=float)
        out[:3] -= state[4:] - self.surface
        out[3] /= self.config.force_scale
        return out

    def on_board(self, points: np.ndarray, surface: np.ndarray) -> np.ndarray:
        within = np.abs(points[:, :2] - surface[:2]) <= self.half_size
        return within[:, 0] & within[:, 1]

    def advance(self, state: np.ndarray, tool_points: np.ndarray) -> np.ndarray | None:
        """The state after the sole followed ``tool_points``; None for a move into the board's side
        (the mental execution forbids it, as a constraint would)."""
        points = tool_points if tool_points.ndim == 2 else np.atleast_2d(tool_points)
        surface = state[4:]
        below = points[:, 2] < surface[2]
        if not below.any():
            return self.state(points[-1], 0.0, surface)
        inside = below & self.on_board(points, surface)
        first = int(np.argmax(inside))  # 0 where none is inside
        if not inside[first]:
            return self.state(points[-1], 0.0, surface)
        # Pressing already (perceived on the surface, within the contact's give) counts as from above.
        came_from_above = (points[first - 1, 2] >= surface[2]) if first > 0 else not (
            state[2] < surface[2] - self.config.contact_slack)
        if not came_from_above:  # would hit the board's side: a move not to make
            return None
        last = points[-1]
        if not inside[-1]:
            return self.state(last, 0.0, surface)
        # On floats from here (one mental press per candidate): the same arithmetic as on the arrays.
        last_x, last_y, last_z = last.tolist()
        top = float(surface[2])
        depth = top - last_z
        compliance, slide = self.compliance(last_x, last_y)
        slide_x, slide_y = slide.tolist()
        return self.state([last_x + slide_x * depth, last_y + slide_y * depth, top], depth / compliance, surface)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        top = self.surface
        low = np.array([top[0] - self.half_size[0], top[1] - self.half_size[1], top[2]])
        high = np.array([top[0] + self.half_size[0], top[1] + self.half_size[1], top[2] + self.config.hover])
        return low, high

    # -- generalized actions -------------------------------------------------------------------------

    def action(self) -> GeneralizedAction:
        """The built-in action: descend onto the stroke's start, press along it at the target force,
        lift off at its end (``goals`` goals: 2 down, the stroke, 2 up)."""
        cfg = self.config
        top = self.surface[2]
        (x0, y0, x1, y1), hover = cfg.stroke, cfg.hover
        pressing = cfg.goals - 4
        along = np.linspace(0.0, 1.0, pressing)
        stroke = [[x0 + (x1 - x0) * a, y0 + (y1 - y0) * a, top, cfg.target_force] for a in along]
        goals = np.array([[x0, y0, top + hover / 2, 0.0], [x0, y0, top, cfg.target_force / 2], *stroke,
                          [x1, y1, top + hover / 2, 0.0], [x1, y1, top + hover, 0.0]])
        goals[:, 3] /= cfg.force_scale
        return action_from_goals([x0, y0, top + hover, 0.0], goals)

    def demo_shift(self, action: GeneralizedAction) -> np.ndarray:
        """(4,) what :meth:`place_demonstrated` adds to the demonstrations' x, y, z (and 0 to Fz)."""
        return np.array([*self.config.demo_offset_xy, self.surface[2] - float(action.goals[:, 2].min()), 0.0])

    def place_demonstrated(self, action: GeneralizedAction) -> GeneralizedAction:
        """A generalized action in the demonstrations' frame (features x, y, z [m], Fz [N]) moved onto
        this board: x, y shifted by ``demo_offset_xy``, z so that its lowest goal lies on the contact
        surface, the force divided by ``force_scale``."""
        shift = self.demo_shift(action)
        scale = np.array([1.0, 1.0, 1.0, 1.0 / self.config.force_scale])
        return GeneralizedAction(goals=(action.goals + shift) * scale, start=(action.start + shift) * scale,
                                 nodes=action.nodes, d_time=action.d_time)


def iron_stops(config: IronConfig, n: int) -> tuple[StopConfig, StopConfig]:
    """(FTE's stop, IET's and OET's per-goal stop): the thesis' 300 generations or 75 without
    improvement for FTE, 300 / n or 75 / n per goal."""
    fte = StopConfig(max_generations=config.generations, stagnation_generations=config.stagnation,
                     stagnation_delta=config.stagnation_delta, tolerance=1e-9)
    per_goal = StopConfig(max_generations=max(1, config.generations // n),
                          stagnation_generations=max(1, config.stagnation // n),
                          stagnation_delta=config.stagnation_delta, tolerance=config.goal_tolerance)
    return fte, per_goal


def iron_oet(config: IronConfig, oet: OetConfig) -> OetConfig:
    """OET's settings on the iron task: localization over goals j..j+2, the iron's goal tolerance, each
    evolution's first population drawn around the joints where the arm is (pressing is a small move
    from there), and a goal no waypoint gets closer to skipped for the next one (instead of evolving it
    again from scratch)."""
    return replace(oet, localization_window=config.localization_window, goal_tolerance=config.goal_tolerance,
                   seed_current=True, seed_spread=config.seed_spread, skip_unreachable=True,
                   retries_without_change=0)


def iron_optimizer(optimizer: OptimizerConfig, config: IronConfig) -> OptimizerConfig:
    """``optimizer`` with the iron task's own SST mutation."""
    return replace(optimizer, sst=replace(optimizer.sst, mutation=config.sst_mutation,
                                          mutation_sigma=config.sst_mutation_sigma))


def load_iron_demonstrations(root: str | Path, action: str = "iron") -> list[FeatureTrajectory]:
    """One (x, y, z, Fz) trajectory per demonstration: the right arm's end effector and the JR3's Fz.

    Each stream's clock is taken from its own first sample (the JR3's clock is offset from the arm's);
    the force is interpolated at the arm's samples. The JR3's Fz reads negative when pressing, so the
    feature is its negation, tared by its first sample (the hand at rest in the air)."""
    arms = demonstration_files(root, action, RIGHT_ARM_STREAM)
    forces = demonstration_files(root, action, FORCE_STREAM)
    if len(arms) != len(forces):
        raise ValueError(f"{len(arms)} arm recordings but {len(forces)} force recordings of {action!r}")
    out = []
    for arm_path, force_path in zip(arms, forces):
        arm_t, arm = read_stream(arm_path)
        force_t, force = read_stream(force_path)
        arm_t, force_t = arm_t - arm_t[0], force_t - force_t[0]
        fz = -(force[:, 2] - force[0, 2])
        values = np.column_stack([arm[:, :3], np.interp(arm_t, force_t, fz)])
        out.append(FeatureTrajectory(arm_t, values, name=f"{action}/{arm_path.name}"))
    return out


def sensed_state(task: IronTask, backend, force: float) -> np.ndarray:
    """The task's state as TEO's sensors give it (``backend``: a ``TeoBackend`` of the iron scene):
    the sole's position, ``force`` (the wrist sensor, averaged by the caller) and the board's surface."""
    surface = backend.board_top() + [0.0, 0.0, backend.config.iron.sole_radius]
    return task.state(backend.tool_position(), force, surface)


class ForceSensingRobot(JointRobot, Protocol):
    """A robot with a wrist force sensor on the tool (TEO's ``TeoBackend`` of the iron scene)."""

    def pressing_force(self) -> float: ...


class IronWorld(ExecutedWorld):
    """The executed iron scene: perception reads the sole's position and the wrist force sensor of the
    physically simulated TEO (``TeoBackend`` with ``scene='iron'``), never the mental model. The
    perceived force is the sensor's mean over the last ``sensing_s`` of each move."""

    task: IronTask

    def __init__(self, motion: JointMotion, task: IronTask) -> None:
        # JointMotion only needs a JointRobot; the iron scene's backend also senses the pressing force.
        self.backend = cast(ForceSensingRobot, motion.robot)
        self.force_trace: list[float] = []
        self._window = max(1, int(round(task.config.sensing_s / self.backend.timestep)))
        super().__init__(motion, task)
        self.reset_task()

    def read(self, force: float) -> np.ndarray:
        """The task state now, with ``force`` as the perceived force."""
        return sensed_state(self.task, self.backend, force)

    def reset_task(self) -> None:
        self.state = self.read(self.backend.pressing_force())

    def on_step(self) -> None:
        self.force_trace.append(self.backend.pressing_force())

    def observe(self, motion: MotionResult) -> np.ndarray:
        steps = len(motion.tool_points)
        tail = self.force_trace[-min(steps, self._window):] if steps else [self.backend.pressing_force()]
        return self.read(float(np.mean(tail)))

    @property
    def peak_force(self) -> float:
        """The largest force the sensor read during any move so far (N)."""
        return float(max(self.force_trace)) if self.force_trace else 0.0


def joints_for(simulator, point: np.ndarray, guess: np.ndarray | None = None, iterations: int = 60) -> np.ndarray:
    """Searched joints (within the simulator's box) that put the tool nearest ``point``: damped least
    squares from the best of a coarse grid (used for the start pose above the board)."""
    point = np.asarray(point, dtype=float)
    if guess is None:
        tools, grid = simulator.workspace_samples(10.0)
        guess = grid[int(np.argmin(np.linalg.norm(tools - point, axis=1)))]
    q = np.array(guess, dtype=float)
    for _ in range(iterations):
        here = simulator.tool_position(q)
        error = point - here
        if np.linalg.norm(error) < 1e-5:
            break
        jacobian = np.empty((3, len(q)))
        for k in range(len(q)):
            dq = np.zeros(len(q))
            dq[k] = 1e-6
            jacobian[:, k] = (simulator.tool_position(q + dq) - here) / 1e-6
        step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + 1e-4 * np.eye(3), error)
        q = np.clip(q + step, simulator.lower, simulator.upper)
    return q
