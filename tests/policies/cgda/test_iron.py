"""The iron task: real MuJoCo contact on TEO's iron scene, the mental pressing model, the demonstrations."""


import numpy as np
import pytest

from policies.cgda.config import GeneralizationConfig, IronConfig, OptimizerConfig, SstConfig
from policies.cgda.generalization import generalize
from policies.cgda.iron import IronTask, IronWorld, iron_optimizer, joints_for, load_iron_demonstrations
from policies.cgda.motion import JointMotion, MotionLimits
from policies.cgda.optimizers import make_optimizer
from service.robots.teo import TeoBackend, TeoConfig, TeoMentalSimulator
from tests.helpers import SHARED_DATA

DATA = SHARED_DATA / "cgda-icra2018"


@pytest.fixture(scope="module")
def scene():
    teo = TeoConfig(scene="iron")
    simulator = TeoMentalSimulator(teo)
    return teo, simulator, IronTask.for_teo(IronConfig(), teo, simulator)


def _world(teo, simulator, task, above):
    robot = TeoBackend(teo)
    q = robot.full_targets(joints_for(simulator, above))
    robot.reset(q)
    indices = teo.search_indices()
    motion = JointMotion(robot, indices, MotionLimits.of(teo.limits, indices), *teo.search_box())
    motion.hold(q)
    return IronWorld(motion, task)


def test_pressing_harder_reads_higher_and_the_mental_model_predicts_it(scene):
    teo, simulator, task = scene
    x, y, top = 0.3, -0.5, task.surface[2]
    above = np.array([x, y, top + 0.05])
    world = _world(teo, simulator, task, above)
    assert abs(world.state[3]) < 0.5  # in free air the gravity-compensated sensor reads about nothing
    forces = []
    for depth in (0.01, 0.03):
        q = joints_for(simulator, [x, y, top - depth], world.searched_joints())
        predicted = task.advance(world.state, simulator.tool_path(world.searched_joints(), q))
        world.execute(q)
        forces.append(world.state[3])
        assert world.state[3] == pytest.approx(predicted[3], rel=0.15)
        assert np.linalg.norm(world.state[:3] - predicted[:3]) < 0.005  # the sole stays on the surface
        assert abs(world.state[2] - top) < 0.002
        world.execute(joints_for(simulator, above, q))
        assert abs(world.state[3]) < 1.0  # lifted off: no force
    assert forces[1] > 2 * forces[0] > 5.0
    assert world.peak_force >= max(forces)


def test_the_pressing_model(scene):
    _, _, task = scene
    top = task.surface[2]
    start = task.state([0.3, -0.5, top + 0.05], 0.0)
    air = task.advance(start, np.array([[0.3, -0.5, top + 0.02]]))
    assert air[3] == 0.0 and air[2] == pytest.approx(top + 0.02)
    press = task.advance(start, np.array([[0.3, -0.5, top + 0.01], [0.3, -0.5, top - 0.02]]))
    deeper = task.advance(start, np.array([[0.3, -0.5, top + 0.01], [0.3, -0.5, top - 0.04]]))
    assert press[2] == top and 0 < press[3] < deeper[3]
    assert task.features(press)[3] == pytest.approx(press[3] / 300.0)
    beside = task.state([0.3, -0.5 - task.half_size[1] - 0.05, top - 0.05], 0.0)
    assert task.advance(beside, np.array([[0.3, -0.5, top - 0.05]])) is None  # into the board's side


def test_the_built_in_action_descends_presses_and_ascends(scene):
    _, _, task = scene
    action = task.action()
    force = action.goals[:, 3] * task.config.force_scale
    assert action.n == task.config.goals and force.max() == pytest.approx(task.config.target_force)
    assert action.start[2] > task.surface[2] and action.goals[-1, 2] > task.surface[2]
    assert np.all(action.goals[force > 0, 2] == task.surface[2])


@pytest.mark.skipif(not DATA.is_dir(), reason=f"the thesis' demonstrations are not at {DATA}")
def test_the_real_iron_demonstrations_give_the_thesis_goal_count(scene):
    demos = load_iron_demonstrations(DATA)
    assert len(demos) == 4 and all(d.feature_count == 4 for d in demos)
    action = generalize(demos, GeneralizationConfig(t_min_s=3.0))
    assert action.n == 9  # the thesis' n; the mean duration alone would give one fewer
    assert int(action.d_time // 3.0) == action.n - 1
    placed = scene[2].place_demonstrated(action)
    assert placed.goals[:, 2].min() == pytest.approx(scene[2].surface[2])
    assert placed.goals[:, 3].max() * 300.0 > 10.0  # the demonstrator pressed: a positive force


def test_the_iron_optimizer_changes_only_the_sst_mutation():
    iron = IronConfig(sst_mutation="gaussian", sst_mutation_sigma=0.07)
    base = OptimizerConfig(sst=SstConfig(population=12, crossover_alpha=0.8))
    changed = iron_optimizer(base, iron)
    assert changed.sst == SstConfig(population=12, crossover_alpha=0.8, mutation="gaussian", mutation_sigma=0.07)
    assert (changed.pso, changed.stop, changed.name) == (base.pso, base.stop, base.name)
    optimizer = make_optimizer(changed, "sst")
    assert optimizer.config.mutation == "gaussian"
