"""Steady-state tournament (SST) genetic algorithm, as in the thesis (ECF's SteadyStateTournament).

Each iteration picks ``tournament`` individuals at random, replaces the worst of them by the
crossover of the two best of the others, mutated with ``mutation_probability``, and evaluates it; a
generation is ``population`` iterations. Crossover is BLX-alpha per gene; mutation redraws one random
gene uniformly in its range (ECF's simple floating-point mutation).
"""

from __future__ import annotations

import numpy as np

from policies.cgda.config import SstConfig, StopConfig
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


class SteadyStateTournament(Optimizer):
    name = "sst"

    def __init__(self, config: SstConfig | None = None) -> None:
        self.config = config or SstConfig()

    @property
    def population_size(self) -> int:
        return self.config.population

    def crossover(self, a: np.ndarray, b: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        # Per gene on Python floats (the same IEEE arithmetic as numpy's, in the same order): for a few
        # genes, a dozen numpy calls per child cost more than the arithmetic.
        alpha = self.config.crossover_alpha
        child = []
        for x, y, r in zip(a.tolist(), b.tolist(), rng.random(a.shape).tolist()):
            low = min(x, y)
            length = max(x, y) - low
            spread = length * alpha
            child.append(low - spread + r * (length + 2 * spread))
        return np.array(child)

    def mutate(self, x: np.ndarray, box: Box, rng: np.random.Generator) -> None:
        gene = int(rng.integers(box.dim))
        if self.config.mutation == "gaussian":
            x[gene] += rng.normal() * self.config.mutation_sigma * box.width[gene]
        else:
            x[gene] = box.lower[gene] + rng.random() * box.width[gene]

    def minimize(self, objective: Objective, box: Box, rng: np.random.Generator, stop: StopConfig,
                 target: float = float("-inf"), initial: np.ndarray | None = None) -> OptimizationResult:
        cfg = self.config
        size = cfg.population
        counter = CountingObjective(objective)
        budget = Budget(counter, stop, target)
        population = initial_population(box, rng, size, initial)
        fitness = evaluate_in_order(population, counter, budget)
        if budget.exhausted():
            return result_of(counter, budget, 0, [counter.best_fitness], population, fitness)
        history = [counter.best_fitness]
        budget.stagnated()
        k = min(cfg.tournament, size)
        score = fitness.item  # the tournament sorts a few Python ints by it: cheaper than numpy's argsort
        for generation in range(1, stop.max_generations + 1):
            for _ in range(size):
                # sorted() is stable, as argsort(kind="stable") is: ties keep the order they were drawn in.
                order = sorted(rng.choice(size, size=k, replace=False).tolist(), key=score)
                worst, first, second = order[-1], order[0], order[1]
                child = self.crossover(population[first], population[second], rng)
                if rng.random() < cfg.mutation_probability:
                    self.mutate(child, box, rng)
                child = box.clip(child)
                population[worst] = child
                fitness[worst] = counter(child)
                if budget.exhausted():
                    history.append(counter.best_fitness)
                    return result_of(counter, budget, generation, history, population, fitness)
            history.append(counter.best_fitness)
            if budget.stagnated():
                return result_of(counter, budget, generation, history, population, fitness)
        return result_of(counter, budget, stop.max_generations, history, population, fitness)
