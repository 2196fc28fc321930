"""CGDA's offline execution strategies: the whole trajectory is evolved before the robot moves.

- FTE (full trajectory evolution): one evolution over all n waypoints at once; fitness = DTW between
  the features after each mentally executed waypoint and the generalized goals.
- IE (individual evolution): each goal alone, from the start state; fitness = distance between the
  features after the one move and that goal.
- IET (individual evolution with trajectory): goal j is evolved after mentally replaying the j - 1
  waypoints already found; fitness = DTW between the observed features so far (with the candidate's)
  and the goals X_1..X_j. The replay is deterministic, so its end state (and its DTW rows) is kept
  rather than recomputed per candidate; the result is the same. Each goal's evolution stops once its
  fitness is no worse than the replayed prefix's discrepancy (plus ``tolerance``), or at its budget.

Every candidate evaluation is one mental execution (the constraints' death penalty stands in for the
ones that are forbidden) and counts as an evaluation. The forbidden ones are also counted apart
(``Plan.forbidden``): the original code's constrained fitness functions count only the candidates a
constraint allows (docs/experiments.md, Table 5).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from policies.cgda.config import StopConfig
from policies.cgda.dtw import DtwRows, dtw
from policies.cgda.generalization import GeneralizedAction
from policies.cgda.mental import MentalExecutor, WorldState
from policies.cgda.optimizers import Box, Optimizer
from policies.cgda.optimizers.base import population_around

STRATEGIES = ("fte", "ie", "iet")


@dataclass
class Plan:
    strategy: str
    waypoints: np.ndarray
    """(k, dof) joint waypoints, in execution order."""
    features: np.ndarray
    """(k, m) the features the mental executions predicted after each waypoint."""
    evaluations: int
    planning_s: float
    goal_fitness: list[float] = field(default_factory=list)
    goal_evaluations: list[int] = field(default_factory=list)
    forbidden: int = 0
    """Of ``evaluations``, the candidates a constraint forbade (given the death penalty, not executed)."""

    def discrepancy(self, goals: np.ndarray) -> float:
        return dtw(self.features, goals)


def _box(executor: MentalExecutor) -> Box:
    return Box(executor.simulator.lower, executor.simulator.upper)


@dataclass
class _Forbidden:
    """How many candidate evaluations got the death penalty."""

    count: int = 0

    def penalty(self, executor: MentalExecutor) -> float:
        self.count += 1
        return executor.penalty


def plan_iet(executor: MentalExecutor, action: GeneralizedAction, optimizer: Optimizer, stop: StopConfig,
             rng: np.random.Generator, start: WorldState, seeding: str = "none", seed_spread: float = 0.0) -> Plan:
    began = time.perf_counter()
    box = _box(executor)
    rows = DtwRows(action.goals)
    state = start
    waypoints: list[np.ndarray] = []
    features: list[np.ndarray] = []
    fitness_per_goal: list[float] = []
    evaluations_per_goal: list[int] = []
    evaluations = 0
    forbidden = _Forbidden()
    last_population = None
    for j in range(action.n):
        prefix = 0.0 if rows.row is None else float(rows.row[j - 1])

        def fitness(q: np.ndarray, state: WorldState = state, j: int = j) -> float:
            after = executor.execute(state, q)
            if after is None:
                return forbidden.penalty(executor)
            return float(rows.peek(executor.features(after))[j])

        seeds = None
        if seeding == "population" and j > 0:
            seeds = last_population
        elif seeding == "waypoints" and waypoints:
            seeds = np.array(waypoints[::-1])
        elif seeding == "around":
            seeds = population_around(state.joints, box, rng, optimizer.population_size, seed_spread)
        result = optimizer.minimize(fitness, box, rng, stop, target=prefix + stop.tolerance, initial=seeds)
        last_population = result.population
        evaluations += result.evaluations
        evaluations_per_goal.append(result.evaluations)
        after = executor.execute(state, result.x)
        if after is None:  # every candidate was forbidden: stay where we are
            after = state
            waypoints.append(np.array(state.joints))
        else:
            waypoints.append(result.x)
        state = after
        observed = executor.features(state)
        rows.append(observed)
        features.append(observed)
        fitness_per_goal.append(result.fitness)
    return Plan("iet", np.array(waypoints), np.array(features), evaluations, time.perf_counter() - began,
                fitness_per_goal, evaluations_per_goal, forbidden.count)


def plan_ie(executor: MentalExecutor, action: GeneralizedAction, optimizer: Optimizer, stop: StopConfig,
            rng: np.random.Generator, start: WorldState) -> Plan:
    began = time.perf_counter()
    box = _box(executor)
    waypoints: list[np.ndarray] = []
    fitness_per_goal: list[float] = []
    evaluations_per_goal: list[int] = []
    evaluations = 0
    forbidden = _Forbidden()
    for j in range(action.n):
        goal = action.goals[j]

        def fitness(q: np.ndarray, goal: np.ndarray = goal) -> float:
            after = executor.execute(start, q)
            if after is None:
                return forbidden.penalty(executor)
            return float(np.linalg.norm(executor.features(after) - goal))

        result = optimizer.minimize(fitness, box, rng, stop, target=stop.tolerance)
        evaluations += result.evaluations
        evaluations_per_goal.append(result.evaluations)
        waypoints.append(result.x)
        fitness_per_goal.append(result.fitness)
    joint_waypoints = np.array(waypoints)
    states, _ = executor.execute_all(start, joint_waypoints)
    features = np.array([executor.features(s) for s in states]) if states else np.zeros((0, action.goals.shape[1]))
    return Plan("ie", joint_waypoints, features, evaluations, time.perf_counter() - began, fitness_per_goal,
                evaluations_per_goal, forbidden.count)


def plan_fte(executor: MentalExecutor, action: GeneralizedAction, optimizer: Optimizer, stop: StopConfig,
             rng: np.random.Generator, start: WorldState) -> Plan:
    began = time.perf_counter()
    box = _box(executor)
    dof, n = box.dim, action.n
    forbidden = _Forbidden()

    def fitness(flat: np.ndarray) -> float:
        states, allowed = executor.execute_all(start, flat.reshape(n, dof))
        if not allowed:
            return forbidden.penalty(executor)
        return dtw(np.array([executor.features(s) for s in states]), action.goals)

    result = optimizer.minimize(fitness, box.tiled(n), rng, stop, target=stop.tolerance)
    waypoints = result.x.reshape(n, dof)
    states, _ = executor.execute_all(start, waypoints)
    features = np.array([executor.features(s) for s in states]) if states else np.zeros((0, action.goals.shape[1]))
    return Plan("fte", waypoints, features, result.evaluations, time.perf_counter() - began, [result.fitness],
                [result.evaluations], forbidden.count)


PLANNERS = {"fte": plan_fte, "ie": plan_ie, "iet": plan_iet}


def plan(strategy: str, executor: MentalExecutor, action: GeneralizedAction, optimizer: Optimizer, stop: StopConfig,
         rng: np.random.Generator, start: WorldState, seeding: str = "none", seed_spread: float = 0.0) -> Plan:
    if strategy == "iet":
        return plan_iet(executor, action, optimizer, stop, rng, start, seeding, seed_spread)
    try:
        planner = PLANNERS[strategy]
    except KeyError:
        raise ValueError(f"unknown strategy {strategy!r} (known: {', '.join(STRATEGIES)})") from None
    return planner(executor, action, optimizer, stop, rng, start)
