"""Mental executions: what a candidate waypoint would do, simulated before anything moves.

A :class:`ToolSimulator` (TEO's is ``service.robots.teo.TeoMentalSimulator``, on its own ``MjData``)
gives the tool path of a joint-space move; a :class:`TaskModel` (the paint wall, the wax circle) turns a
tool path into the task's next state and its features. :class:`MentalExecutor` joins them, with the
constraints' death penalty. Everything here is pure: states go in, new states come out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from policies.cgda.constraints import ConstraintSet
from policies.cgda.generalization import GeneralizedAction


class ToolSimulator(Protocol):
    lower: np.ndarray
    upper: np.ndarray

    def tool_path(self, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        """(K, 3) tool positions along the move from ``q_from`` to ``q_to``, the last at ``q_to``."""
        ...


class TaskModel(Protocol):
    feature_count: int

    def empty(self) -> Any: ...

    def advance(self, state: Any, tool_points: np.ndarray) -> Any:
        """The task's state after the tool followed ``tool_points``; None if the task forbids the move."""
        ...

    def features(self, state: Any) -> np.ndarray: ...

    def bounds(self) -> tuple[np.ndarray, np.ndarray]: ...

    def action(self) -> GeneralizedAction:
        """The task's own generalized action (what a planner follows when given none)."""
        ...


@dataclass(frozen=True)
class WorldState:
    """Where the searched joints are and the task's state (e.g. the wall, who painted what)."""

    joints: np.ndarray
    task: Any


class MentalExecutor:
    def __init__(self, simulator: ToolSimulator, task: TaskModel, constraints: ConstraintSet | None = None) -> None:
        self.simulator = simulator
        self.task = task
        self.constraints = constraints or ConstraintSet()
        self.executions = 0

    def initial(self, joints: np.ndarray) -> WorldState:
        return WorldState(np.asarray(joints, dtype=float), self.task.empty())

    def features(self, state: WorldState) -> np.ndarray:
        return self.task.features(state.task)

    def execute(self, state: WorldState, target: np.ndarray) -> WorldState | None:
        """The state after moving to ``target``, or None when a constraint forbids the move."""
        target = np.asarray(target, dtype=float)
        if not self.constraints.allows_joints(state.joints, target):
            return None
        path = self.simulator.tool_path(state.joints, target)
        self.executions += 1
        if not self.constraints.allows_path(path):
            return None
        task = self.task.advance(state.task, path)
        return None if task is None else WorldState(target, task)

    def execute_all(self, state: WorldState, waypoints: np.ndarray) -> tuple[list[WorldState], bool]:
        """States after each waypoint in turn; stops at the first forbidden one (second value False)."""
        states: list[WorldState] = []
        for waypoint in np.atleast_2d(waypoints):
            next_state = self.execute(state, waypoint)
            if next_state is None:
                return states, False
            states.append(next_state)
            state = next_state
        return states, True

    @property
    def penalty(self) -> float:
        return self.constraints.death_penalty
