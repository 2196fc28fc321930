"""The MuJoCo Panda: model built from the DH parameters, and the RobotBackend behaviour."""

from __future__ import annotations

import dataclasses
import re

import mujoco
import numpy as np
import pytest

from service.config import ActuatorConfig, JointLimits, RobotConfig
from service.robots import panda as panda_module
from service.robots.panda import LINK_BODIES, MujocoPanda, find_menagerie_panda, panda_mjcf

DT = 0.001
CONFIG = RobotConfig()

# Franka's published kinematics (Craig's modified DH), written out independently of the model code.
DH_A = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088]
DH_D = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0]
DH_ALPHA = [0.0, -np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2]
FLANGE = 0.107
TCP = 0.1034


def rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def translation(x: float, y: float, z: float) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, 3] = (x, y, z)
    return transform


def dh_frames(q: np.ndarray) -> list[np.ndarray]:
    """Base-frame transforms of joint frames 1..7, then the hand (flange turned -pi/4), then the TCP."""
    frames, transform = [], np.eye(4)
    for a, d, alpha, theta in zip(DH_A, DH_D, DH_ALPHA, q):
        transform = transform @ rot_x(alpha) @ translation(a, 0, 0) @ rot_z(theta) @ translation(0, 0, d)
        frames.append(transform)
    hand = transform @ translation(0, 0, FLANGE) @ rot_z(-np.pi / 4)
    return frames + [hand, hand @ translation(0, 0, TCP)]


def random_joint_positions(rng: np.random.Generator, joints: JointLimits = CONFIG.joints) -> np.ndarray:
    return rng.uniform(joints.lower, joints.upper)


@pytest.fixture
def panda() -> MujocoPanda:
    return MujocoPanda(CONFIG, DT)


def test_model_has_seven_hinges_with_the_configured_ranges_and_actuators(panda):
    model = panda.model
    assert model.njnt == 7 and model.nu == 14  # a position servo and a velocity damper per joint
    assert all(model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE for j in range(7))
    np.testing.assert_array_equal(model.jnt_range[:, 0], CONFIG.joints.lower)
    np.testing.assert_array_equal(model.jnt_range[:, 1], CONFIG.joints.upper)
    np.testing.assert_array_equal(model.actuator_ctrlrange[:7], model.jnt_range)
    np.testing.assert_array_equal(model.actuator_gainprm[:7, 0], CONFIG.actuators.stiffness)
    np.testing.assert_array_equal(model.actuator_biasprm[:7, 1], -CONFIG.actuators.stiffness)
    np.testing.assert_array_equal(model.actuator_gainprm[7:, 0], CONFIG.actuators.damping)
    np.testing.assert_array_equal(model.actuator_biasprm[7:, 2], -CONFIG.actuators.damping)
    assert model.opt.timestep == DT
    for name in LINK_BODIES:
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        assert model.body_gravcomp[body] == 1.0 and model.body_mass[body] > 0.1
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp") == panda.tcp_site_id >= 0
    assert panda.joint_count == 7 and panda.timestep == DT


def test_model_follows_the_config():
    joints = dataclasses.replace(CONFIG.joints, lower=[-1.0] * 7, upper=[1.0] * 7)
    config = dataclasses.replace(CONFIG, joints=joints, home=[0.0] * 7,
                                 actuators=ActuatorConfig(stiffness=1234.0, damping=56.0))
    model = mujoco.MjModel.from_xml_string(panda_mjcf(config, 0.002))
    np.testing.assert_array_equal(model.jnt_range, [[-1.0, 1.0]] * 7)
    np.testing.assert_array_equal(model.actuator_gainprm[:7, 0], 1234.0)
    np.testing.assert_array_equal(model.actuator_gainprm[7:, 0], 56.0)
    assert model.opt.timestep == 0.002


def test_forward_kinematics_matches_the_dh_chain(panda):
    rng = np.random.default_rng(7)
    for _ in range(10):
        q = random_joint_positions(rng)
        panda.reset(q)
        expected = dh_frames(q)
        np.testing.assert_allclose(panda.tool_position(), expected[-1][:3, 3], atol=1e-6, rtol=0)
        frames = panda.link_frames()
        assert [frame.name for frame in frames] == list(LINK_BODIES)
        for frame, transform in zip(frames, expected[:-1]):
            np.testing.assert_allclose(frame.position, transform[:3, 3], atol=1e-6, rtol=0)
            np.testing.assert_allclose(frame.rotation, transform[:3, :3], atol=1e-6, rtol=0)
        tcp_rotation = panda.data.site_xmat[panda.tcp_site_id].reshape(3, 3)
        np.testing.assert_allclose(tcp_rotation, expected[-1][:3, :3], atol=1e-6, rtol=0)


def test_reset_puts_the_robot_at_rest_with_matching_set_points(panda):
    q = np.asarray(CONFIG.home) + 0.1
    panda.step()
    panda.reset(q)
    np.testing.assert_array_equal(panda.joint_positions(), q)
    np.testing.assert_array_equal(panda.joint_velocities(), np.zeros(7))
    np.testing.assert_array_equal(panda.data.ctrl[:7], q)
    np.testing.assert_array_equal(panda.data.ctrl[7:], np.zeros(7))
    assert panda.data.time == 0.0


def test_holds_still_at_its_set_point(panda):
    for _ in range(1000):
        panda.step()
    np.testing.assert_allclose(panda.joint_positions(), CONFIG.home, atol=1e-6, rtol=0)


def test_tracks_a_commanded_joint_target(panda):
    target = np.asarray(CONFIG.home) + np.array([0.3, -0.2, 0.25, 0.3, -0.3, 0.2, -0.3])
    panda.command(target)
    for _ in range(int(0.5 / DT)):
        panda.step()
    np.testing.assert_allclose(panda.joint_positions(), target, atol=5e-3, rtol=0)
    assert np.abs(panda.joint_velocities()).max() < 0.1


def test_frames_after_a_step_are_those_of_the_new_state(panda):
    panda.command(np.asarray(CONFIG.home) + 0.5)
    for _ in range(50):
        panda.step()
    expected = dh_frames(panda.joint_positions())
    np.testing.assert_allclose(panda.tool_position(), expected[-1][:3, 3], atol=1e-9, rtol=0)
    np.testing.assert_allclose(panda.link_frames()[3].position, expected[3][:3, 3], atol=1e-9, rtol=0)


@pytest.mark.parametrize("bad", [np.full(7, np.nan), np.array([0.0] * 6 + [np.inf]), np.zeros(6), np.zeros((7, 1))])
def test_rejects_malformed_joint_vectors(panda, bad):
    with pytest.raises(ValueError):
        panda.command(bad)
    with pytest.raises(ValueError):
        panda.reset(bad)
    np.testing.assert_array_equal(panda.data.ctrl[:7], CONFIG.home)


def test_link_geometry_is_drawn_in_the_frames_it_names(panda):
    frame_names = {frame.name for frame in panda.link_frames()}
    geometry = panda.link_geometry()
    assert {shape.name for shape in geometry} == frame_names
    assert all(shape.radius > 0 and shape.start != shape.end for shape in geometry)
    for frame in panda.link_frames():
        np.testing.assert_allclose(frame.rotation @ frame.rotation.T, np.eye(3), atol=1e-12)


def test_falls_back_to_the_built_in_model_without_a_menagerie(monkeypatch, tmp_path):
    monkeypatch.setenv("ROBOT_DESCRIPTIONS_CACHE", str(tmp_path))
    if find_menagerie_panda() is not None:
        pytest.skip("a Menagerie package is installed here")
    with pytest.warns(UserWarning, match="built-in Panda"):
        panda = MujocoPanda(dataclasses.replace(CONFIG, use_menagerie=True), DT)
    assert panda.model.nu == 14


def test_loads_a_menagerie_style_model_and_adds_the_tcp(monkeypatch, tmp_path):
    # A stand-in for Menagerie's panda.xml: same body and joint names, no tcp site.
    xml = re.sub(r'<site name="tcp"[^>]*/>', "", panda_mjcf(CONFIG, 0.002))
    menagerie = tmp_path / "mujoco_menagerie" / panda_module.MENAGERIE_PANDA
    menagerie.parent.mkdir(parents=True)
    menagerie.write_text(xml)
    monkeypatch.setenv("ROBOT_DESCRIPTIONS_CACHE", str(tmp_path))
    if find_menagerie_panda() != menagerie:
        pytest.skip("a Menagerie package is installed here")
    panda = MujocoPanda(dataclasses.replace(CONFIG, use_menagerie=True), DT)
    assert panda.model.opt.timestep == DT
    np.testing.assert_allclose(panda.tool_position(), dh_frames(np.asarray(CONFIG.home))[-1][:3, 3], atol=1e-9)
