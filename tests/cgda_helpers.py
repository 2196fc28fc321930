"""Shared by the CGDA tests: the real SST optimiser, keeping the first populations it is handed."""

from policies.cgda.optimizers import make_optimizer


class RecordingSst:
    def __init__(self):
        self.optimizer = make_optimizer()
        self.population_size = self.optimizer.population_size
        self.initial = []

    def minimize(self, objective, box, rng, stop, target=float("-inf"), initial=None):
        self.initial.append(initial)
        return self.optimizer.minimize(objective, box, rng, stop, target, initial)
