import numpy as np
import pytest

from clients.commands.bench_cgda import Teo
from policies.cgda.collaborator import SimulatedCollaborator
from policies.cgda.config import CollaboratorConfig, OetConfig, StopConfig
from policies.cgda.experiments import run_oet
from policies.cgda.mental import MentalExecutor
from policies.cgda.oet import OetPlanner
from policies.cgda.optimizers import make_optimizer
from policies.cgda.paint import COLLABORATOR, ROBOT, PaintWall
from tests.cgda_helpers import RecordingSst


@pytest.fixture(scope="module")
def teo():
    return Teo.build()


def _planner(teo, wall, seed, config=None):
    return OetPlanner(MentalExecutor(teo.simulator, wall), wall.action(), make_optimizer(), StopConfig(),
                      config or OetConfig(), np.random.default_rng(seed))


def test_oet_paint_run_finishes_the_wall(teo):
    wall = PaintWall()
    planner = _planner(teo, wall, seed=0)
    result = run_oet(planner, teo.world(wall, wall.centres))
    assert result.final[0] == pytest.approx(100.0)
    assert planner.status.done and planner.status.reason == "goal reached"
    assert planner.status.goal_index == 16
    assert result.evaluations == planner.status.evaluations == sum(s.evaluations for s in planner.history)
    assert len(result.planning_s) == len(result.motion_s) == result.waypoints
    assert all(s.rit_s == pytest.approx(s.planning_s + s.motion_s) for s in planner.history)
    assert all(m > 0.1 for m in result.motion_s)  # simulated seconds of executed motion


def test_collaborator_cells_are_seen_at_the_next_perception_and_skipped(teo):
    wall = PaintWall()
    world = teo.world(wall, wall.centres)
    planner = _planner(teo, wall, seed=3)
    # one step, step by step as a daemon would drive it
    waypoint = planner.plan_next(world.perceive())
    step = world.execute(waypoint)
    planner.record_motion(step.motion.duration_s)
    robot_cells = set(np.flatnonzero(world.state == ROBOT).tolist())
    assert len(robot_cells) >= 1 and planner.status.last_motion_s == step.motion.duration_s
    # the collaborator paints four cells while nobody is looking
    theirs = [c for c in range(16) if c not in robot_cells][:4]
    world.update_task(lambda s: wall.mark(s, theirs))
    perceived = world.perceive()
    assert perceived.features[0] == pytest.approx(6.25 * (len(robot_cells) + 4))
    planner.plan_next(perceived)
    assert planner.status.goal_index == len(robot_cells) + 4  # localization jumped ahead
    assert planner.history[-1].predicted[0] == pytest.approx(perceived.features[0] + 6.25)
    step = world.execute(planner.history[-1].waypoint)
    planner.record_motion(step.motion.duration_s)
    # ... and so on to the end: no waypoint is spent on the collaborator's cells
    result = run_oet(planner, world)
    assert result.final[0] == pytest.approx(100.0)
    assert result.wasted == 0
    assert all(world.state[c] == COLLABORATOR for c in theirs)
    assert planner.status.steps <= 16 - 4 + 1


@pytest.mark.parametrize("left", [5, 0])  # a middle cell, and the hardest to reach (top, nearest the mid-plane)
def test_the_last_cell_left_by_the_collaborator_is_painted_in_one_waypoint(teo, left):
    wall = PaintWall()
    world = teo.world(wall, wall.centres)
    world.update_task(lambda s: wall.mark(s, [c for c in range(16) if c != left]))
    planner = _planner(teo, wall, seed=1)
    result = run_oet(planner, world)
    assert result.final[0] == pytest.approx(100.0) and world.state[left] == ROBOT
    assert result.waypoints == 1 and result.wasted == 0 and planner.status.goal_index == 16


def test_simulated_collaborator_run_finishes_the_wall(teo):
    wall = PaintWall()
    planner = _planner(teo, wall, seed=2)
    person = SimulatedCollaborator(CollaboratorConfig(probability=0.5), np.random.default_rng(7))
    result = run_oet(planner, teo.world(wall, wall.centres), person, wall)
    assert result.final[0] == pytest.approx(100.0)
    assert result.collaborator_cells >= 1
    assert result.waypoints <= 16 - result.collaborator_cells + 2


def test_step_limit_and_reset(teo):
    wall = PaintWall()
    planner = _planner(teo, wall, seed=0, config=OetConfig(max_steps_factor=1.0))
    assert planner.max_steps == 16
    world = teo.world(wall, wall.centres)
    planner.status.steps = planner.max_steps
    assert planner.plan_next(world.perceive()) is None and planner.status.reason == "step limit"
    planner.reset()
    assert not planner.status.done and planner.status.steps == 0 and planner.history == []


def test_planner_from_config_with_constraints(teo):
    from policies.cgda.config import CgdaConfig, ConstraintConfig, SpatialConstraintConfig

    config = CgdaConfig(constraints=ConstraintConfig(spatial=SpatialConstraintConfig(enabled=True)))
    wall = PaintWall(config.paint)
    planner = OetPlanner.from_config(teo.simulator, wall, config, rng=np.random.default_rng(0))
    assert planner.n == 16 and planner.executor.constraints.spatial
    world = teo.world(wall, wall.centres)
    waypoint = planner.plan_next(world.perceive())
    lower, upper = planner.executor.constraints.spatial[0].lower, planner.executor.constraints.spatial[0].upper
    tool = teo.simulator.tool_position(waypoint)
    assert np.all(tool >= lower) and np.all(tool <= upper)


@pytest.mark.parametrize("spread", [0.0, 0.02])
def test_the_first_population_is_drawn_around_the_arm_with_a_seed_spread(teo, spread):
    wall = PaintWall()
    optimizer = RecordingSst()
    planner = OetPlanner(MentalExecutor(teo.simulator, wall), wall.action(), optimizer, StopConfig(),
                         OetConfig(seed_current=True, seed_spread=spread), np.random.default_rng(0))
    perceived = teo.world(wall, wall.centres).perceive()
    assert planner.plan_next(perceived) is not None
    first = optimizer.initial[0]
    np.testing.assert_array_equal(first[0], planner.box.clip(perceived.joints))
    if spread == 0.0:
        assert len(first) == 1  # the rest uniform over the box, drawn by the optimiser
    else:
        assert len(first) == optimizer.population_size
        assert np.all(first >= planner.box.lower) and np.all(first <= planner.box.upper)
        sd = np.std(first[1:] - first[0], axis=0) / planner.box.width
        assert np.all(sd < 3 * spread)  # near the arm: uniform over the box would give about 0.29
