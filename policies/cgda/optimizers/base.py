"""The one small interface every optimiser implements: minimise f over a box, counting evaluations."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from policies.cgda.config import StopConfig

Objective = Callable[[np.ndarray], float]


@dataclass(frozen=True)
class Box:
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        lower = np.asarray(self.lower, dtype=float).reshape(-1)
        upper = np.asarray(self.upper, dtype=float).reshape(-1)
        if lower.shape != upper.shape or np.any(lower >= upper):
            raise ValueError("a box needs lower < upper in every dimension")
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)

    @property
    def dim(self) -> int:
        return len(self.lower)

    @cached_property
    def width(self) -> np.ndarray:
        # Cached: the optimisers read it once per mutation (a frozen box never changes).
        return self.upper - self.lower

    def sample(self, rng: np.random.Generator, count: int) -> np.ndarray:
        return self.lower + rng.random((count, self.dim)) * self.width

    def clip(self, x: np.ndarray) -> np.ndarray:
        # np.clip's result, without its argument handling (several microseconds per call, once per
        # evaluated candidate).
        return np.minimum(np.maximum(x, self.lower), self.upper)

    def tiled(self, times: int) -> Box:
        """The box repeated ``times`` times (a whole trajectory of waypoints at once)."""
        return Box(np.tile(self.lower, times), np.tile(self.upper, times))


@dataclass
class OptimizationResult:
    x: np.ndarray
    fitness: float
    evaluations: int
    generations: int
    reached_target: bool
    history: list[float] = field(default_factory=list)
    """Best evaluated fitness after the initial population and after each generation."""
    population: np.ndarray | None = None
    """The final population (or the swarm's personal bests), best first, to seed a next evolution."""


class CountingObjective:
    """Wraps f: counts calls and remembers the best point actually evaluated."""

    def __init__(self, objective: Objective) -> None:
        self.objective = objective
        self.evaluations = 0
        self.best_x: np.ndarray | None = None
        self.best_fitness = float("inf")

    def __call__(self, x: np.ndarray) -> float:
        value = float(self.objective(x))
        self.evaluations += 1
        if value < self.best_fitness or self.best_x is None:
            self.best_fitness, self.best_x = value, np.array(x, dtype=float)
        return value


class Budget:
    """Tracks the stop criteria of one evolution."""

    def __init__(self, counter: CountingObjective, stop: StopConfig, target: float) -> None:
        self.counter, self.stop, self.target = counter, stop, target
        self._best = float("inf")
        self._stale = 0

    def stagnated(self) -> bool:
        """Called once per generation: True once ``stop.stagnation_generations`` generations in a row
        have not improved the best fitness."""
        if self.counter.best_fitness < self._best - self.stop.stagnation_delta or self._best == float("inf"):
            self._best, self._stale = self.counter.best_fitness, 0
            return False
        self._stale += 1
        return 0 < self.stop.stagnation_generations <= self._stale

    def reached_target(self) -> bool:
        return self.counter.best_fitness <= self.target

    def exhausted(self) -> bool:
        limit = self.stop.max_evaluations
        return self.reached_target() or (limit > 0 and self.counter.evaluations >= limit)


def evaluate_in_order(points: np.ndarray, counter: CountingObjective, budget: Budget) -> np.ndarray:
    """The fitness of each point in turn, until the budget is exhausted (np.inf for the points after)."""
    out = np.full(len(points), np.inf)
    for i, x in enumerate(points):
        out[i] = counter(x)
        if budget.exhausted():
            break
    return out


class Optimizer(ABC):
    name: str

    @property
    @abstractmethod
    def population_size(self) -> int:
        """How many points the first population (or swarm) holds."""

    @abstractmethod
    def minimize(self, objective: Objective, box: Box, rng: np.random.Generator, stop: StopConfig,
                 target: float = float("-inf"), initial: np.ndarray | None = None) -> OptimizationResult:
        """Minimise ``objective`` over ``box`` until the best fitness is at most ``target`` or the
        ``stop`` budget runs out. ``initial`` (k, dim) seeds the first population."""


def population_around(point: np.ndarray, box: Box, rng: np.random.Generator, size: int, spread: float) -> np.ndarray:
    """(size, dim) ``point`` and ``size - 1`` Gaussian neighbours of it (sd ``spread`` x each gene's range),
    clipped to the box: a first population for searching small moves from where the robot is. With
    ``spread`` 0 only ``point`` (1, dim), and the optimiser draws the rest uniformly over the box."""
    point = np.asarray(point, dtype=float)
    if spread <= 0:
        return box.clip(point[None, :])
    noise = rng.normal(size=(size - 1, len(point)))
    return box.clip(np.vstack([point, point + noise * spread * box.width]))


def initial_population(box: Box, rng: np.random.Generator, size: int, initial: np.ndarray | None) -> np.ndarray:
    population = box.sample(rng, size)
    if initial is not None and len(initial):
        seeds = box.clip(np.atleast_2d(np.asarray(initial, dtype=float)))[:size]
        population[: len(seeds)] = seeds
    return population


def result_of(counter: CountingObjective, budget: Budget, generations: int, history: list[float],
              population: np.ndarray | None = None, fitness: np.ndarray | None = None) -> OptimizationResult:
    assert counter.best_x is not None
    if population is not None and fitness is not None:
        population = population[np.argsort(fitness, kind="stable")].copy()
    return OptimizationResult(x=counter.best_x, fitness=counter.best_fitness, evaluations=counter.evaluations,
                              generations=generations, reached_target=budget.reached_target(), history=history,
                              population=population)
