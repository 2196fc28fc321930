import math

import numpy as np
import pytest

from policies.cgda.config import ConstraintConfig, VelocityConstraintConfig
from policies.cgda.constraints import build_constraints
from policies.cgda.mental import MentalExecutor
from policies.cgda.paint import PaintWall
from service.robots.teo import TeoMentalSimulator

DEG = math.pi / 180


@pytest.fixture(scope="module")
def simulator():
    return TeoMentalSimulator()


def test_mental_execution_paints_the_cells_along_the_tool_path(simulator):
    wall = PaintWall()
    executor = MentalExecutor(simulator, wall)
    start = executor.initial(np.zeros(3))
    reach_wall = np.array([80 * DEG, 20 * DEG, 0.0])
    after = executor.execute(start, reach_wall)
    path = simulator.tool_path(np.zeros(3), reach_wall)
    assert np.allclose(after.joints, reach_wall)
    painted = np.flatnonzero(after.task)
    assert len(painted) >= 1
    closest = np.linalg.norm(path[:, None, :] - wall.centres[None], axis=2).min(axis=0)
    assert np.array_equal(np.flatnonzero(closest < wall.config.threshold), painted)
    assert np.count_nonzero(start.task) == 0  # pure
    assert executor.features(after)[0] == pytest.approx(6.25 * len(painted))
    states, allowed = executor.execute_all(start, np.array([reach_wall, np.zeros(3)]))
    assert allowed and len(states) == 2


def test_forbidden_moves_return_none(simulator):
    constraints = build_constraints(ConstraintConfig(velocity=VelocityConstraintConfig(enabled=True, max_step_deg=10)),
                                    PaintWall().bounds())
    executor = MentalExecutor(simulator, PaintWall(), constraints)
    start = executor.initial(np.zeros(3))
    assert executor.execute(start, np.array([20 * DEG, 0.0, 0.0])) is None
    assert executor.execute(start, np.array([5 * DEG, 0.0, 0.0])) is not None
    states, allowed = executor.execute_all(start, np.array([[5 * DEG, 0, 0], [30 * DEG, 0, 0]]))
    assert not allowed and len(states) == 1
