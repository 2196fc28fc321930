"""PSO with adaptive fuzzy fitness granulation (AFFG-PSO).

A small pool of granules (evaluated points with their fitness) stands in for the objective: a particle
whose Gaussian similarity ``exp(-(|x - c| / (width * diagonal))^2)`` to its most similar granule reaches
``similarity_threshold`` takes that granule's fitness and the granule's life grows by one; any other
particle is evaluated and becomes a new granule (life 1), evicting the least-lived granule when the pool
already holds ``max_granules``. Only evaluated points can become the result.
"""

from __future__ import annotations

import numpy as np

from policies.cgda.config import AffgConfig, PsoConfig
from policies.cgda.optimizers.base import Box, Budget, CountingObjective
from policies.cgda.optimizers.pso import ParticleSwarm


class FuzzyGranulationSwarm(ParticleSwarm):
    name = "affg_pso"

    def __init__(self, config: PsoConfig | None = None, granulation: AffgConfig | None = None) -> None:
        super().__init__(config)
        self.granulation = granulation or AffgConfig()
        self.inherited = 0

    def start(self, box: Box) -> None:
        self._scale = self.granulation.width * float(np.linalg.norm(box.width))
        self._centres: list[np.ndarray] = []
        self._fitness: list[float] = []
        self._life: list[int] = []
        self.inherited = 0

    def similarity(self, x: np.ndarray) -> np.ndarray:
        if not self._centres:
            return np.zeros(0)
        distance = np.linalg.norm(np.asarray(self._centres) - x, axis=1)
        return np.exp(-((distance / self._scale) ** 2))

    def _remember(self, x: np.ndarray, value: float) -> None:
        if len(self._centres) >= self.granulation.max_granules:
            evict = int(np.argmin(self._life))
            del self._centres[evict], self._fitness[evict], self._life[evict]
        self._centres.append(np.array(x))
        self._fitness.append(value)
        self._life.append(1)

    def assign_fitness(self, positions: np.ndarray, counter: CountingObjective, budget: Budget,
                       rng: np.random.Generator, iteration: int, personal: np.ndarray, personal_fitness: np.ndarray,
                       best: int) -> np.ndarray:
        if iteration == 1 and not self._centres:  # seed the pool with the initial swarm's best points
            for i in np.argsort(personal_fitness)[: self.granulation.max_granules]:
                self._remember(personal[i], float(personal_fitness[i]))
        out = np.full(len(positions), np.inf)
        for i, x in enumerate(positions):
            similarity = self.similarity(x)
            nearest = int(np.argmax(similarity)) if similarity.size else -1
            if nearest >= 0 and similarity[nearest] >= self.granulation.similarity_threshold:
                out[i] = self._fitness[nearest]
                self._life[nearest] += 1
                self.inherited += 1
                continue
            out[i] = counter(x)
            self._remember(x, out[i])
            if budget.exhausted():
                break
        return out
