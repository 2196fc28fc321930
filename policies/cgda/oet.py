"""Online Evolved Trajectories (OET): plan one waypoint at a time against what is perceived now.

Each step: perception (the caller reads P_t and the task's state, e.g. the wall with the cells the
collaborator painted, and the robot's searched joints), localization (j = the goal nearest P_t at or
after the last one reached), evolution of the next waypoint U_{j+1} with mental executions from the
perceived state against X_{j+1} (fitness: the Euclidean distance between the features after the
candidate and X_{j+1}; an evolution whose best waypoint would change the features by no more than
``goal_tolerance`` is run again, up to
``retries_without_change`` times), and execution by the caller. The loop ends when the perceived features reach
X_n (within ``goal_tolerance``), when localized at X_n no candidate gets closer to it by more than
``goal_tolerance`` (further steps would only wiggle about it, each a whole evolution), or after
ceil(max_steps_factor * n) waypoints. Goals after j that P_t already meets within ``goal_tolerance`` are
skipped (generalized goals can be closer together than the features can move).

:class:`OetPlanner` keeps the loop's state explicit so that a daemon can drive it step by step: it
perceives, calls :meth:`OetPlanner.plan_next`, executes the waypoint its own way (e.g. smoothed by
Ruckig) and reports the motion's duration with :meth:`OetPlanner.record_motion`. RIT (the time between
two real executions) is kept in its two parts: planning (perception to the chosen waypoint) and motion.

A daemon's paint mode, in short::

    wall = PaintWall(config.paint); live = LiveWall(wall)
    planner = OetPlanner.from_config(TeoMentalSimulator(teo_config), wall, config)
    while True:                              # each time the previous motion has finished
        began = time.perf_counter()          # collaborator cells already marked on ``live``
        perceived = PerceivedState(live.features(), backend.search_positions(), live.snapshot(), began)
        waypoint = planner.plan_next(perceived)
        if waypoint is None: break           # planner.status.reason says why
        ...execute ``waypoint`` (Ruckig), painting ``live`` with the tool's path...
        planner.record_motion(seconds)
    # planner.status: goal_index, evaluations, steps, last_planning_s, last_motion_s, last_rit_s
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from policies.cgda.config import CgdaConfig, OetConfig, StopConfig
from policies.cgda.constraints import build_constraints
from policies.cgda.generalization import GeneralizedAction
from policies.cgda.localization import localize, next_target
from policies.cgda.mental import MentalExecutor, TaskModel, ToolSimulator, WorldState
from policies.cgda.optimizers import Box, OptimizationResult, Optimizer, make_optimizer
from policies.cgda.optimizers.base import population_around


@dataclass(frozen=True)
class PerceivedState:
    """One perception: the features P_t, the searched joints and the task's state (e.g. the wall)."""

    features: np.ndarray
    joints: np.ndarray
    task: Any
    perceived_at: float | None = None
    """``time.perf_counter()`` when perception began (planning time is counted from it)."""


@dataclass
class OetStep:
    index: int
    localized: int
    """j: the goal the perceived features were nearest to."""
    target: int
    """j + 1: the goal the waypoint was evolved for."""
    waypoint: np.ndarray
    fitness: float
    predicted: np.ndarray
    """The features the mental execution predicted after the waypoint."""
    evaluations: int
    planning_s: float
    planning_cpu_s: float = 0.0
    """The planning thread's CPU time for this step: what planning costs, whatever else the machine runs."""
    motion_s: float | None = None

    @property
    def rit_s(self) -> float | None:
        return None if self.motion_s is None else self.planning_s + self.motion_s


@dataclass
class OetStatus:
    goal_index: int = 0
    """The last goal localized (0 is the start, n the final goal)."""
    evaluations: int = 0
    steps: int = 0
    done: bool = False
    reason: str = ""
    last_planning_s: float = 0.0
    last_motion_s: float = 0.0

    @property
    def last_rit_s(self) -> float:
        return self.last_planning_s + self.last_motion_s


class OetPlanner:
    def __init__(self, executor: MentalExecutor, action: GeneralizedAction, optimizer: Optimizer,
                 stop: StopConfig | None = None, config: OetConfig | None = None,
                 rng: np.random.Generator | None = None) -> None:
        self.executor = executor
        self.action = action
        self.optimizer = optimizer
        self.stop = stop or StopConfig()
        self.config = config or OetConfig()
        self.rng = rng or np.random.default_rng()
        self.box = Box(executor.simulator.lower, executor.simulator.upper)
        self.goals = action.with_start()
        self.status = OetStatus()
        self.history: list[OetStep] = []
        self._steps_before = 0

    @classmethod
    def from_config(cls, simulator: ToolSimulator, task: TaskModel, config: CgdaConfig | None = None,
                    action: GeneralizedAction | None = None, rng: np.random.Generator | None = None) -> OetPlanner:
        """A planner for ``task`` (its own generalized action unless ``action`` is given) with the
        configured optimiser, stop criteria and constraints."""
        config = config or CgdaConfig()
        executor = MentalExecutor(simulator, task, build_constraints(config.constraints, task.bounds()))
        return cls(executor, action or task.action(), make_optimizer(config.optimizer), config.optimizer.stop,
                   config.oet, rng)

    @property
    def n(self) -> int:
        return self.action.n

    @property
    def max_steps(self) -> int:
        return int(math.ceil(self.config.max_steps_factor * self.n))

    def reset(self) -> None:
        """Start again (e.g. a fresh wall)."""
        self.status = OetStatus()
        self.history = []
        self._steps_before = 0

    def resume(self) -> None:
        """Go on after the loop ended (e.g. the world was disturbed), from the goal localized last,
        with a fresh step budget."""
        self.status.done, self.status.reason = False, ""
        self._steps_before = self.status.steps

    def localize(self, features: np.ndarray) -> int:
        return localize(features, self.goals, self.status.goal_index, self.config.localization_window)

    def goal_reached(self, features: np.ndarray) -> bool:
        return bool(np.linalg.norm(np.asarray(features, dtype=float) - self.goals[-1]) <= self.config.goal_tolerance)

    def plan_next(self, perceived: PerceivedState) -> np.ndarray | None:
        """The next waypoint (searched joint positions), or None when the loop is over."""
        began = perceived.perceived_at if perceived.perceived_at is not None else time.perf_counter()
        cpu_began = time.thread_time()
        status = self.status
        if status.done:
            return None
        j = self.localize(perceived.features)
        status.goal_index = j
        if self.goal_reached(perceived.features):
            status.done, status.reason = True, "goal reached"
            return None
        if status.steps - self._steps_before >= self.max_steps:
            status.done, status.reason = True, "step limit"
            return None
        target_index = next_target(perceived.features, self.goals, j, self.config.goal_tolerance)
        start = WorldState(np.asarray(perceived.joints, dtype=float), perceived.task)
        now = np.asarray(perceived.features, dtype=float)
        evaluations = 0
        while True:
            current = float(np.linalg.norm(now - self.goals[target_index]))
            result, predicted, spent = self._evolve(start, self.goals[target_index], now)
            evaluations += spent
            window = self.config.localization_window
            furthest = self.n if window <= 0 else min(self.n, j + window)  # never past what localization sees
            if (not self.config.skip_unreachable or target_index >= furthest
                    or result.fitness < current - self.config.goal_tolerance):
                break
            target_index += 1  # no waypoint gets closer to this goal than staying: aim at the next one
        status.evaluations += evaluations
        last = j == self.n or (self.config.skip_unreachable and target_index == self.n)
        if last and result.fitness >= current - max(1e-12, self.config.goal_tolerance):  # no real gain left
            status.done, status.reason = True, "final goal, as close as reachable"
            status.last_planning_s = time.perf_counter() - began
            return None
        planning = time.perf_counter() - began
        status.steps += 1
        status.last_planning_s = planning
        self.history.append(OetStep(index=status.steps, localized=j, target=target_index, waypoint=result.x,
                                    fitness=result.fitness, predicted=predicted, evaluations=evaluations,
                                    planning_s=planning, planning_cpu_s=time.thread_time() - cpu_began))
        return result.x

    def _evolve(self, start: WorldState, target: np.ndarray,
                now: np.ndarray) -> tuple[OptimizationResult, np.ndarray, int]:
        """(the best evolution's result, its predicted features, evaluations) for ``target`` from
        ``start``. An evolution whose best waypoint would move the features by no more than
        ``goal_tolerance`` is run again from a fresh population, up to ``retries_without_change``
        times; the best of the attempts is kept."""
        executor, penalty = self.executor, self.executor.penalty

        def fitness(q: np.ndarray) -> float:
            after = executor.execute(start, q)
            if after is None:
                return penalty
            # np.linalg.norm's own arithmetic (the root of the difference's dot product), without its
            # argument handling: this runs once per evaluation.
            difference = executor.features(after) - target
            return math.sqrt(difference.dot(difference))

        evaluations = 0
        best: tuple[OptimizationResult, np.ndarray] | None = None
        for attempt in range(1 + self.config.retries_without_change):
            # A retry starts afresh: seeded with where the arm is, the first evolution stayed there.
            seeds = self._first_population(start.joints) if self.config.seed_current and attempt == 0 else None
            result = self.optimizer.minimize(fitness, self.box, self.rng, self.stop, target=self.stop.tolerance,
                                             initial=seeds)
            evaluations += result.evaluations
            after = executor.execute(start, result.x)
            predicted = executor.features(after) if after is not None else now
            if best is None or result.fitness <= best[0].fitness:
                best = (result, predicted)
                if np.linalg.norm(predicted - now) > self.config.goal_tolerance:  # it would get somewhere
                    break
        assert best is not None  # the loop runs at least once: retries_without_change >= 0 (validated)
        return best[0], best[1], evaluations

    def _first_population(self, joints: np.ndarray) -> np.ndarray:
        """The perceived joints, then (with ``seed_spread``) the rest of the first population around them."""
        return population_around(joints, self.box, self.rng, self.optimizer.population_size, self.config.seed_spread)

    def record_motion(self, seconds: float) -> None:
        """The executed motion of the last waypoint took ``seconds``."""
        self.status.last_motion_s = float(seconds)
        if self.history:
            self.history[-1].motion_s = float(seconds)

    def planning_times(self) -> np.ndarray:
        return np.array([s.planning_s for s in self.history])

    def planning_cpu_times(self) -> np.ndarray:
        return np.array([s.planning_cpu_s for s in self.history])

    def motion_times(self) -> np.ndarray:
        return np.array([s.motion_s for s in self.history if s.motion_s is not None])


def run_loop(planner: OetPlanner, perceive: Callable[[], PerceivedState],
             execute: Callable[[np.ndarray], float]) -> OetStatus:
    """The whole OET loop: perceive, plan the next waypoint, ``execute`` it (returning the motion's
    seconds), until the planner says it is done."""
    while True:
        waypoint = planner.plan_next(perceive())
        if waypoint is None:
            return planner.status
        planner.record_motion(execute(waypoint))
