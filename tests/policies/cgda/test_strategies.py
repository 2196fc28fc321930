import numpy as np
import pytest

from policies.cgda.config import StopConfig
from policies.cgda.dtw import dtw
from policies.cgda.mental import MentalExecutor
from policies.cgda.optimizers import make_optimizer
from policies.cgda.paint import PaintWall
from policies.cgda.strategies import plan
from service.robots.teo import TeoMentalSimulator
from tests.cgda_helpers import RecordingSst


@pytest.fixture(scope="module")
def executor():
    return MentalExecutor(TeoMentalSimulator(), PaintWall())


def test_iet_with_sst_paints_the_wall_one_cell_per_goal(executor):
    action = executor.task.action()
    result = plan("iet", executor, action, make_optimizer(), StopConfig(), np.random.default_rng(0),
                  executor.initial(np.zeros(3)))
    assert result.waypoints.shape == (16, 3)
    assert result.features[-1, 0] >= 87.5
    assert result.evaluations >= 16 * 10  # at least one population per goal
    assert result.discrepancy(action.goals) == pytest.approx(dtw(result.features, action.goals))
    # replaying the plan from the start gives the planned features (the replay cache is exact)
    states, allowed = executor.execute_all(executor.initial(np.zeros(3)), result.waypoints)
    assert allowed and np.allclose([executor.features(s) for s in states], result.features)


@pytest.mark.parametrize("strategy", ["fte", "ie"])
def test_fte_and_ie_give_a_whole_trajectory(executor, strategy):
    action = executor.task.action()
    result = plan(strategy, executor, action, make_optimizer(), StopConfig(max_generations=2),
                  np.random.default_rng(1), executor.initial(np.zeros(3)))
    assert result.waypoints.shape == (16, 3) and result.features.shape == (16, 1)
    expected = 10 + 2 * 10 if strategy == "fte" else None
    if expected is not None:
        assert result.evaluations == expected
    else:
        assert result.evaluations <= 16 * 30


def test_unknown_strategy_is_rejected(executor):
    with pytest.raises(ValueError, match="unknown strategy"):
        plan("xyz", executor, executor.task.action(), make_optimizer(), StopConfig(), np.random.default_rng(0),
             executor.initial(np.zeros(3)))


@pytest.mark.parametrize("strategy", ["fte", "ie", "iet"])
def test_each_strategy_counts_the_candidates_a_constraint_forbade(strategy):
    from policies.cgda.config import ConstraintConfig, SpatialConstraintConfig
    from policies.cgda.constraints import build_constraints

    wall = PaintWall()
    # a box 1 cm around the wall: most random joint candidates put the brush outside it
    constraints = build_constraints(ConstraintConfig(spatial=SpatialConstraintConfig(enabled=True, dilation=0.01)),
                                    wall.bounds())
    constrained = MentalExecutor(TeoMentalSimulator(), wall, constraints)
    penalty = constraints.death_penalty
    seen = []

    def counted(name):  # the real optimiser, keeping each candidate's fitness as it saw it
        optimizer = make_optimizer(name=name)
        minimize = optimizer.minimize

        def wrapped(objective, *args, **kwargs):
            return minimize(lambda x: seen.append(objective(x)) or seen[-1], *args, **kwargs)

        optimizer.minimize = wrapped  # type: ignore[method-assign]
        return optimizer

    result = plan(strategy, constrained, wall.action(), counted("sst"), StopConfig(max_generations=2),
                  np.random.default_rng(3), constrained.initial(np.zeros(3)))
    assert len(seen) == result.evaluations
    assert 0 < result.forbidden == sum(value == penalty for value in seen) <= result.evaluations

    free = plan(strategy, MentalExecutor(TeoMentalSimulator(), wall), wall.action(), make_optimizer(),
                StopConfig(max_generations=2), np.random.default_rng(3), constrained.initial(np.zeros(3)))
    assert free.forbidden == 0


def test_iet_seeded_around_draws_each_first_population_near_the_joints_reached():
    executor = MentalExecutor(TeoMentalSimulator(), PaintWall())
    optimizer = RecordingSst()
    start = executor.initial(np.zeros(3))
    result = plan("iet", executor, executor.task.action(), optimizer, StopConfig(max_generations=2),
                  np.random.default_rng(0), start, seeding="around", seed_spread=0.02)
    reached = [start.joints, *result.waypoints[:-1]]
    assert len(optimizer.initial) == len(reached) == 16
    width = executor.simulator.upper - executor.simulator.lower
    for first, joints in zip(optimizer.initial, reached):
        assert first.shape == (optimizer.population_size, 3)
        np.testing.assert_allclose(first[0], np.clip(joints, executor.simulator.lower, executor.simulator.upper))
        assert np.all(np.std(first[1:] - first[0], axis=0) / width < 0.06)
