import math

import mujoco
import numpy as np
import pytest

from policies.cgda.paint import PaintWall
from service.robots.base import RobotBackend
from service.robots.teo import JOINT_NAMES, TeoBackend, TeoConfig, TeoMentalSimulator, build_model

DEG = math.pi / 180


@pytest.fixture(scope="module")
def simulator():
    return TeoMentalSimulator()


def _body_position(model, data, name):
    return data.xpos[model.body(name).id]


def test_published_kinematics():
    model = build_model()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    assert _body_position(model, data, "waist")[2] == pytest.approx(0.3)
    assert _body_position(model, data, "trunk")[2] == pytest.approx(0.4932)
    assert np.allclose(_body_position(model, data, "r_shoulder"), [0.0, -0.338, 0.7982])
    assert np.allclose(_body_position(model, data, "l_shoulder"), [0.0, 0.338, 0.7982])
    assert np.allclose(_body_position(model, data, "r_forearm"), [0.0, -0.338, 0.7982 - 0.329])
    assert np.allclose(_body_position(model, data, "r_wrist"), [0.0, -0.338, 0.7982 - 0.329 - 0.202])
    assert np.allclose(data.site_xpos[model.site("r_tool").id], [0.0, -0.338, 0.7982 - 0.329 - 0.469])


def test_joint_signs(simulator):
    shoulder = np.array([0.0, -0.338, 0.7982])
    forward = simulator.tool_position(np.array([90 * DEG, 0.0, 0.0]))  # flexion raises the arm forward
    assert np.allclose(forward, shoulder + [0.798, 0.0, 0.0])
    outward = simulator.tool_position(np.array([0.0, 90 * DEG, 0.0]))  # abduction raises it away from the body
    assert np.allclose(outward, shoulder + [0.0, -0.798, 0.0])
    elbow = simulator.tool_position(np.array([0.0, 0.0, 90 * DEG]))  # elbow flexion bends the forearm forward
    assert np.allclose(elbow, shoulder + [0.469, 0.0, -0.329])


def test_search_box_and_joint_limits():
    config = TeoConfig()
    lower, upper = config.search_box()
    assert np.allclose(np.degrees(lower), -15.0) and np.allclose(np.degrees(upper), 100.0)
    for index in config.search_indices():
        assert config.limits.lower[index] <= lower[0] and config.limits.upper[index] >= upper[0]
    assert [JOINT_NAMES[i] for i in config.search_indices()] == [
        "r_shoulder_flexion", "r_shoulder_abduction", "r_elbow_flexion"]


def test_every_wall_cell_is_reachable(simulator):
    points, grid = simulator.workspace_samples(5.0)
    assert len(points) == len(grid)
    assert PaintWall().unreachable(points) == []


def test_tool_path_is_the_straight_joint_line_finely_sampled(simulator):
    q0, q1 = np.zeros(3), np.array([90 * DEG, 30 * DEG, 45 * DEG])
    path = simulator.tool_path(q0, q1)
    assert np.allclose(path[-1], simulator.tool_position(q1))
    assert np.max(np.linalg.norm(np.diff(path, axis=0), axis=1)) <= simulator.config.path_resolution + 1e-9
    middle = simulator.tool_position((q0 + q1) / 2)
    assert np.min(np.linalg.norm(path - middle, axis=1)) < simulator.config.path_resolution


def test_every_sample_of_a_tool_path_is_the_forward_kinematics_of_its_joints(simulator):
    q0, q1 = np.array([-0.1, 0.4, 1.2]), np.array([1.1, -0.2, 0.3])
    path = simulator.tool_path(q0, q1)
    fractions = np.arange(1, len(path) + 1) / len(path)
    expected = [simulator.tool_position(q) for q in q0 + fractions[:, None] * (q1 - q0)]
    assert np.array_equal(path, np.array(expected))


def test_mental_executions_never_touch_the_executed_robot():
    robot = TeoBackend()
    simulator = TeoMentalSimulator()
    robot.reset(robot.full_targets(np.array([0.5, 0.2, 0.3])))
    before_q, before_tool = robot.joint_positions(), robot.tool_position()
    simulator.tool_path(np.zeros(3), np.array([1.5, 1.0, 1.0]))
    assert simulator.data is not robot.data
    assert np.array_equal(robot.joint_positions(), before_q) and np.array_equal(robot.tool_position(), before_tool)


def test_backend_implements_the_interface_and_tracks_targets():
    robot = TeoBackend(wall_cells=PaintWall().centres)
    assert isinstance(robot, RobotBackend)
    assert robot.joint_count == len(JOINT_NAMES) and robot.timestep == pytest.approx(0.001)
    target = robot.full_targets(np.array([0.6, 0.3, 0.8]))
    robot.command(target)
    for _ in range(1500):
        robot.step()
    assert np.allclose(robot.joint_positions(), target, atol=2e-3)  # gravity-compensated servos
    assert np.allclose(robot.search_positions(), [0.6, 0.3, 0.8], atol=2e-3)
    assert np.allclose(robot.tool_position(), TeoMentalSimulator().tool_position(np.array([0.6, 0.3, 0.8])), atol=3e-3)
    assert robot.joint_velocities().shape == (robot.joint_count,)
    frames = {f.name: f for f in robot.link_frames()}
    assert np.allclose(frames["r_shoulder"].position, [0.0, -0.338, 0.7982])
    geometry = {g.name for g in robot.link_geometry()}
    assert {"r_upper_arm", "r_forearm", "r_hand"} <= geometry
    robot.set_cell_colour(0, (1.0, 0.0, 0.0, 1.0))
    robot.reset(np.zeros(robot.joint_count))
    assert np.allclose(robot.joint_positions(), 0.0)


def test_commands_are_clipped_to_the_joint_limits():
    robot = TeoBackend()
    robot.command(np.full(robot.joint_count, 10.0))
    assert np.all(robot.data.ctrl <= np.array(robot.config.limits.upper) + 1e-12)


def test_joint_limits_are_in_the_model():
    config = TeoConfig()
    model = build_model(config)
    for name, lo, hi in zip(JOINT_NAMES, config.limits.lower, config.limits.upper):
        joint = model.joint(name)
        assert model.jnt_limited[joint.id] and np.allclose(model.jnt_range[joint.id], [lo, hi])
