"""Evolutionary optimisers behind one interface (:class:`Optimizer.minimize`)."""

from __future__ import annotations

from policies.cgda.config import OptimizerConfig
from policies.cgda.optimizers.affg_pso import FuzzyGranulationSwarm
from policies.cgda.optimizers.base import Box, CountingObjective, Objective, OptimizationResult, Optimizer
from policies.cgda.optimizers.fi_pso import FitnessInheritanceSwarm
from policies.cgda.optimizers.pso import ParticleSwarm
from policies.cgda.optimizers.sst import SteadyStateTournament

OPTIMIZERS = ("sst", "pso", "affg_pso", "fi_pso")


def make_optimizer(config: OptimizerConfig | None = None, name: str | None = None) -> Optimizer:
    config = config or OptimizerConfig()
    name = name or config.name
    if name == "sst":
        return SteadyStateTournament(config.sst)
    if name == "pso":
        return ParticleSwarm(config.pso)
    if name == "affg_pso":
        return FuzzyGranulationSwarm(config.pso, config.affg)
    if name == "fi_pso":
        return FitnessInheritanceSwarm(config.pso, config.fi)
    raise ValueError(f"unknown optimizer {name!r} (known: {', '.join(OPTIMIZERS)})")


__all__ = ["Box", "CountingObjective", "FitnessInheritanceSwarm", "FuzzyGranulationSwarm", "OPTIMIZERS", "Objective",
           "OptimizationResult", "Optimizer", "ParticleSwarm", "SteadyStateTournament", "make_optimizer"]
