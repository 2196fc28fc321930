import numpy as np
import pytest

from policies.cgda.config import AffgConfig, FiConfig, OptimizerConfig, PsoConfig, SstConfig, StopConfig
from policies.cgda.optimizers import OPTIMIZERS, Box, CountingObjective, make_optimizer
from policies.cgda.optimizers.affg_pso import FuzzyGranulationSwarm
from policies.cgda.optimizers.fi_pso import FitnessInheritanceSwarm

OPTIMUM = np.array([0.3, -1.2, 2.0])
BOX = Box(np.full(3, -3.0), np.full(3, 3.0))


def sphere(x: np.ndarray) -> float:
    return float(np.sum((x - OPTIMUM) ** 2))


@pytest.mark.parametrize("name", OPTIMIZERS)
def test_each_optimizer_finds_the_minimum_of_a_shifted_sphere(name):
    optimizer = make_optimizer(name=name)
    result = optimizer.minimize(sphere, BOX, np.random.default_rng(1), StopConfig(max_generations=150))
    assert result.fitness < 0.05
    assert np.linalg.norm(result.x - OPTIMUM) < 0.25
    assert np.all(result.x >= BOX.lower) and np.all(result.x <= BOX.upper)
    assert result.history == sorted(result.history, reverse=True)  # best-so-far never gets worse


@pytest.mark.parametrize("name", OPTIMIZERS)
def test_evaluations_are_counted_and_the_target_stops_early(name):
    calls = []

    def f(x):
        calls.append(1)
        return sphere(x)

    result = make_optimizer(name=name).minimize(f, BOX, np.random.default_rng(2), StopConfig(max_generations=500),
                                                target=1.0)
    assert result.reached_target and result.fitness <= 1.0
    assert result.evaluations == len(calls)
    assert result.fitness == pytest.approx(sphere(result.x))  # the result was really evaluated


def test_sst_generation_is_population_size_iterations():
    config = SstConfig(population=10)
    result = make_optimizer(OptimizerConfig(sst=config), "sst").minimize(
        sphere, BOX, np.random.default_rng(0), StopConfig(max_generations=7))
    assert result.evaluations == 10 + 7 * 10
    assert result.generations == 7
    assert len(result.population) == 10


def test_pso_evaluates_the_whole_swarm_each_iteration():
    result = make_optimizer(OptimizerConfig(pso=PsoConfig(swarm=12)), "pso").minimize(
        sphere, BOX, np.random.default_rng(0), StopConfig(max_generations=5))
    assert result.evaluations == 12 * 6


def test_fi_pso_inherits_its_share_instead_of_evaluating():
    optimizer = FitnessInheritanceSwarm(PsoConfig(swarm=20), FiConfig(inherited_share=0.55))
    result = optimizer.minimize(sphere, BOX, np.random.default_rng(0), StopConfig(max_generations=10))
    assert optimizer.inherited == 11 * 10
    assert result.evaluations == 20 + 9 * 10


def test_affg_pso_keeps_at_most_three_granules_and_skips_evaluations():
    optimizer = FuzzyGranulationSwarm(PsoConfig(swarm=10), AffgConfig(max_granules=3, similarity_threshold=0.5,
                                                                       width=0.05))
    result = optimizer.minimize(sphere, BOX, np.random.default_rng(0), StopConfig(max_generations=60))
    assert len(optimizer._centres) <= 3
    assert optimizer.inherited > 0
    assert result.evaluations + optimizer.inherited == 10 * 61


def test_counting_objective_remembers_the_best_evaluated_point():
    counter = CountingObjective(sphere)
    for x in (np.zeros(3), OPTIMUM, np.ones(3)):
        counter(x)
    assert counter.evaluations == 3 and np.array_equal(counter.best_x, OPTIMUM) and counter.best_fitness == 0.0


def test_seeded_population_starts_from_the_seeds():
    result = make_optimizer(name="sst").minimize(sphere, BOX, np.random.default_rng(0), StopConfig(max_generations=1),
                                                 target=1e-12, initial=OPTIMUM[None])
    assert result.evaluations == 1 and result.fitness == 0.0


def test_box_validation_and_tiling():
    with pytest.raises(ValueError):
        Box(np.zeros(2), np.zeros(2))
    tiled = BOX.tiled(4)
    assert tiled.dim == 12 and np.all(tiled.lower == -3.0)


def test_unknown_optimizer_is_rejected():
    with pytest.raises(ValueError, match="unknown optimizer"):
        make_optimizer(name="cma")


def test_stagnation_stops_an_evolution_that_no_longer_improves():
    box = Box(np.zeros(2), np.ones(2))
    flat = make_optimizer(OptimizerConfig(), 'sst').minimize(lambda x: 1.0, box, np.random.default_rng(0),
                                            StopConfig(max_generations=50, stagnation_generations=2))
    assert flat.evaluations == 10 + 2 * 10 and flat.generations == 2
    sloped = make_optimizer(OptimizerConfig(), 'sst').minimize(lambda x: float(x.sum()), box, np.random.default_rng(0),
                                              StopConfig(max_generations=50, stagnation_generations=2,
                                                         stagnation_delta=10.0))
    assert sloped.generations == 2  # improvements smaller than the delta do not count


def test_fi_pso_personal_bests_are_evaluated_points():
    evaluated = []

    def sphere(x):
        evaluated.append(np.array(x))
        return float(np.sum((x - 0.3) ** 2))

    box = Box(np.zeros(3), np.ones(3))
    swarm = FitnessInheritanceSwarm()
    result = swarm.minimize(sphere, box, np.random.default_rng(2), StopConfig(max_generations=15))
    assert swarm.inherited > 0
    seen = np.array(evaluated)
    for best in result.population:
        assert np.min(np.linalg.norm(seen - best, axis=1)) < 1e-12  # never an inherited guess
