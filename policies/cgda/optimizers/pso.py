"""Particle swarm optimisation: inertia, c1 = c2 = 2, clamped velocity, one random factor per particle.

``v <- w v + c1 r1 (p - x) + c2 r2 (g - x)`` with scalars r1, r2 ~ U(0, 1) drawn per particle (not per
dimension), each velocity component clamped to ``velocity_clamp`` times its dimension's range and the
position clipped to the box (the velocity component that hit a bound is zeroed). One iteration moves
the whole swarm; subclasses decide which particles are really evaluated (:meth:`assign_fitness`).
"""

from __future__ import annotations

import numpy as np

from policies.cgda.config import PsoConfig, StopConfig
from policies.cgda.optimizers.base import (
    Box,
    Budget,
    CountingObjective,
    Objective,
    OptimizationResult,
    Optimizer,
    evaluate_in_order,
    initial_population,
    result_of,
)


class ParticleSwarm(Optimizer):
    name = "pso"

    def __init__(self, config: PsoConfig | None = None) -> None:
        self.config = config or PsoConfig()

    @property
    def population_size(self) -> int:
        return self.config.swarm

    def start(self, box: Box) -> None:
        """Reset any per-run state (subclasses)."""

    def may_become_personal_best(self, size: int) -> np.ndarray:
        """(size,) which particles of the last :meth:`assign_fitness` may replace their personal best."""
        return np.ones(size, dtype=bool)

    def assign_fitness(self, positions: np.ndarray, counter: CountingObjective, budget: Budget,
                       rng: np.random.Generator, iteration: int, personal: np.ndarray, personal_fitness: np.ndarray,
                       best: int) -> np.ndarray:
        """The fitness of each particle; plain PSO evaluates them all (stopping early at the target)."""
        return evaluate_in_order(positions, counter, budget)

    def minimize(self, objective: Objective, box: Box, rng: np.random.Generator, stop: StopConfig,
                 target: float = float("-inf"), initial: np.ndarray | None = None) -> OptimizationResult:
        cfg = self.config
        size = cfg.swarm
        counter = CountingObjective(objective)
        budget = Budget(counter, stop, target)
        self.start(box)
        vmax = cfg.velocity_clamp * box.width
        x = initial_population(box, rng, size, initial)
        v = (rng.random((size, box.dim)) * 2 - 1) * vmax
        fitness = evaluate_in_order(x, counter, budget)
        if budget.exhausted():
            return result_of(counter, budget, 0, [counter.best_fitness], x, fitness)
        personal, personal_fitness = x.copy(), fitness.copy()
        best = int(np.argmin(personal_fitness))
        history = [counter.best_fitness]
        budget.stagnated()
        for iteration in range(1, stop.max_generations + 1):
            r1 = rng.random((size, 1))
            r2 = rng.random((size, 1))
            v = cfg.inertia * v + cfg.c1 * r1 * (personal - x) + cfg.c2 * r2 * (personal[best] - x)
            v = np.clip(v, -vmax, vmax)
            moved = x + v
            x = box.clip(moved)
            v[moved != x] = 0.0
            fitness = self.assign_fitness(x, counter, budget, rng, iteration, personal, personal_fitness, best)
            better = (fitness < personal_fitness) & self.may_become_personal_best(len(x))
            personal[better], personal_fitness[better] = x[better], fitness[better]
            best = int(np.argmin(personal_fitness))
            history.append(counter.best_fitness)
            if budget.exhausted() or budget.stagnated():
                return result_of(counter, budget, iteration, history, personal, personal_fitness)
        return result_of(counter, budget, stop.max_generations, history, personal, personal_fitness)
