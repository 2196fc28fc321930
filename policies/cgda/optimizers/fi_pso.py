"""PSO with fitness inheritance (FI-PSO).

In every iteration after the first evaluation of the swarm, a random ``inherited_share`` of the
particles is not evaluated: each inherits the inverse-distance weighted mean of the fitness of its own
best point and of the swarm's best point. The rest are evaluated; only evaluated points can become the
result, and the target is only checked on evaluated points.
"""

from __future__ import annotations

import numpy as np

from policies.cgda.config import FiConfig, PsoConfig
from policies.cgda.optimizers.base import Budget, CountingObjective
from policies.cgda.optimizers.pso import ParticleSwarm


class FitnessInheritanceSwarm(ParticleSwarm):
    name = "fi_pso"

    def __init__(self, config: PsoConfig | None = None, inheritance: FiConfig | None = None) -> None:
        super().__init__(config)
        self.inheritance = inheritance or FiConfig()
        self.inherited = 0
        self._inherit = np.zeros(0, dtype=bool)

    def may_become_personal_best(self, size: int) -> np.ndarray:
        # An inherited estimate lies between the particle's best and the swarm's, so it always looks
        # better than the particle's own best: taken as one, unevaluated points would replace the
        # evaluated bests and steer the swarm on guesses.
        return ~self._inherit

    def assign_fitness(self, positions: np.ndarray, counter: CountingObjective, budget: Budget,
                       rng: np.random.Generator, iteration: int, personal: np.ndarray, personal_fitness: np.ndarray,
                       best: int) -> np.ndarray:
        size = len(positions)
        share = int(round(self.inheritance.inherited_share * size))
        inherit = np.zeros(size, dtype=bool)
        inherit[rng.choice(size, size=share, replace=False)] = True
        self._inherit = inherit
        out = np.full(size, np.inf)
        for i, x in enumerate(positions):
            if inherit[i]:
                d_own = np.linalg.norm(x - personal[i]) + 1e-12
                d_best = np.linalg.norm(x - personal[best]) + 1e-12
                w_own, w_best = 1.0 / d_own, 1.0 / d_best
                out[i] = (w_own * personal_fitness[i] + w_best * personal_fitness[best]) / (w_own + w_best)
                self.inherited += 1
                continue
            out[i] = counter(x)
            if budget.exhausted():
                break
        return out
