"""The differential IK on the real MuJoCo Panda: convergence, and the limits its trajectory keeps."""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable

import mujoco
import numpy as np
import pytest

from service.config import RobotConfig, Workspace
from service.robots.ik import DifferentialIK, braking_speed
from service.robots.panda import MujocoPanda
from service.teleop.smoother import CartesianSmoother

DT = 0.001
CONFIG = RobotConfig()
JOINTS = CONFIG.joints
LOWER = np.asarray(JOINTS.lower) + JOINTS.margin
UPPER = np.asarray(JOINTS.upper) - JOINTS.margin
MAX_VELOCITY = np.asarray(JOINTS.max_velocity) * CONFIG.ik.velocity_scale
MAX_ACCELERATION = np.asarray(JOINTS.max_acceleration) * CONFIG.ik.velocity_scale
SHOULDER = np.array([0.0, 0.0, 0.333])
REACH = 0.9
"""Distance from the shoulder within which the tool reaches (the stretched arm gets to about 0.94 m)."""


@pytest.fixture(scope="module")
def panda() -> MujocoPanda:
    return MujocoPanda(CONFIG, DT)


@pytest.fixture
def ik(panda) -> DifferentialIK:
    return DifferentialIK(panda.model, panda.tcp_site_id, JOINTS, CONFIG.ik, DT, CONFIG.home)


class ToolKinematics:
    """Forward kinematics of the tool on a scratch MjData."""

    def __init__(self, panda: MujocoPanda) -> None:
        self._model, self._data, self._site = panda.model, mujoco.MjData(panda.model), panda.tcp_site_id

    def position(self, q: np.ndarray) -> np.ndarray:
        self._data.qpos[:] = q
        mujoco.mj_kinematics(self._model, self._data)
        return self._data.site_xpos[self._site].copy()

    def rotation(self, q: np.ndarray) -> np.ndarray:
        self.position(q)
        return self._data.site_xmat[self._site].reshape(3, 3).copy()


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(a @ b.T) - 1.0) / 2.0, -1.0, 1.0)))


def reachable_workspace_targets() -> list[np.ndarray]:
    box = Workspace()
    corners = [np.array(corner) for corner in itertools.product(*zip(box.min, box.max))]
    inside = list(np.random.default_rng(3).uniform(box.min, box.max, size=(8, 3)))
    targets = corners + [(np.asarray(box.min) + box.max) / 2] + inside
    return [target for target in targets if np.linalg.norm(target - SHOULDER) <= REACH]


def run(ik: DifferentialIK, targets: Callable[[int], np.ndarray], ticks: int) -> np.ndarray:
    """Commanded joint positions, the reset state first."""
    return np.array([ik.q] + [ik.step(targets(tick)) for tick in range(ticks)])


def assert_within_motion_limits(trajectory: np.ndarray) -> np.ndarray:
    """The commanded ``trajectory`` keeps the scaled velocity and acceleration limits; its velocity."""
    assert np.isfinite(trajectory).all()
    velocity = np.diff(trajectory, axis=0) / DT
    assert (np.abs(velocity) <= MAX_VELOCITY * (1 + 1e-9)).all()
    acceleration = np.diff(velocity, axis=0) / DT
    assert (np.abs(acceleration) <= MAX_ACCELERATION * (1 + 1e-6)).all()
    return velocity


def assert_within_joint_limits(trajectory: np.ndarray) -> None:
    """... and the shrunk position limits, approached no faster than it can brake over the distance
    left before each step."""
    velocity = assert_within_motion_limits(trajectory)
    assert (trajectory >= LOWER - 1e-9).all() and (trajectory <= UPPER + 1e-9).all()
    before = trajectory[:-1]
    assert (velocity <= np.sqrt(2 * MAX_ACCELERATION * (UPPER - before).clip(0)) + 1e-9).all()
    assert (-velocity <= np.sqrt(2 * MAX_ACCELERATION * (before - LOWER).clip(0)) + 1e-9).all()


def alternating(a, b) -> Callable[[int], np.ndarray]:
    return lambda tick: np.asarray(b if tick % 2 else a, dtype=float)


def switching(a, b, period: int) -> Callable[[int], np.ndarray]:
    return lambda tick: np.asarray(b if (tick // period) % 2 else a, dtype=float)


def random_jumps(seed: int) -> Callable[[int], np.ndarray]:
    rng = np.random.default_rng(seed)
    return lambda tick: rng.uniform(-3.0, 3.0, 3)


ADVERSARIAL = {
    "far behind": lambda tick: np.array([-3.0, 0.1, 0.3]),
    "far below": lambda tick: np.array([0.2, 0.0, -5.0]),
    "extremes every tick": alternating([2.0, 2.0, 2.0], [-2.0, -2.0, -1.0]),
    "extremes every 150 ticks": switching([0.8, -0.9, 1.3], [-0.6, 0.9, -0.5], 150),
    "random jumps": random_jumps(11),
}


def test_converges_to_reachable_workspace_targets_from_home(ik, panda):
    kinematics = ToolKinematics(panda)
    targets = reachable_workspace_targets()
    assert len(targets) >= 12  # the box's far upper corners are out of reach
    for target in targets:
        ik.reset(CONFIG.home)
        errors = []
        for tick in range(1, 4001):
            q = ik.step(target)
            if tick % 100 == 0:
                errors.append(np.linalg.norm(kinematics.position(q) - target))
                if len(errors) >= 4 and max(errors[-4:]) < 1e-3:  # and has stayed there for 0.3 s
                    break
        assert max(errors[-4:]) < 1e-3, f"{target}: {errors[-1] * 1e3:.2f} mm off after {tick} ticks"


def test_holds_the_orientation_near_home(ik, panda):
    kinematics = ToolKinematics(panda)
    held = kinematics.rotation(np.asarray(CONFIG.home))
    start = kinematics.position(np.asarray(CONFIG.home))
    for offset in ([0.1, 0.0, 0.0], [0.0, 0.15, 0.0], [0.0, 0.0, -0.15], [-0.1, -0.1, 0.1]):
        ik.reset(CONFIG.home)
        trajectory = run(ik, lambda tick: start + offset, 1000)
        worst = max(rotation_angle(kinematics.rotation(q), held) for q in trajectory[::50])
        assert worst < np.radians(1.0)
        assert np.linalg.norm(kinematics.position(trajectory[-1]) - start - offset) < 1e-4


def test_posture_task_moves_toward_home_without_moving_the_tool(ik, panda):
    kinematics = ToolKinematics(panda)
    start = np.asarray(CONFIG.home) + np.array([0.4, 0.0, -0.4, 0.0, 0.0, 0.0, 0.0])
    tool = kinematics.position(start)
    ik.reset(start)
    trajectory = run(ik, lambda tick: tool, 3000)
    assert np.linalg.norm(trajectory[-1] - CONFIG.home) < 0.75 * np.linalg.norm(start - CONFIG.home)
    assert max(np.linalg.norm(kinematics.position(q) - tool) for q in trajectory[::100]) < 1e-3


def test_follows_a_moving_target_closely(ik, panda):
    kinematics = ToolKinematics(panda)
    centre = kinematics.position(np.asarray(CONFIG.home))

    def target(tick: int) -> np.ndarray:  # 0.3 m/s peak along y, ramped in over the first second
        t = tick * DT
        phase = 1.5 * (t * t / 2 if t < 1.0 else t - 0.5)
        return centre + [0.0, 0.2 * np.sin(phase), 0.0]

    trajectory = run(ik, target, 3000)
    errors = [np.linalg.norm(kinematics.position(q) - target(tick - 1)) for tick, q in enumerate(trajectory)]
    assert max(errors[1500::25]) < 1e-3


@pytest.mark.parametrize("name", ADVERSARIAL)
def test_adversarial_targets_keep_the_trajectory_within_limits(ik, name):
    trajectory = run(ik, ADVERSARIAL[name], 2000)
    assert_within_joint_limits(trajectory)
    np.testing.assert_allclose(ik.dq, (trajectory[-1] - trajectory[-2]) / DT, atol=1e-9)


def test_far_targets_drive_joints_to_their_limits_and_no_further(ik, panda):
    trajectory = run(ik, ADVERSARIAL["far behind"], 2000)
    assert_within_joint_limits(trajectory)
    closest = np.minimum(trajectory - LOWER, UPPER - trajectory).min()
    assert closest < 1e-2  # it did press against a limit
    kinematics = ToolKinematics(panda)
    target = ADVERSARIAL["far behind"](0)
    assert np.linalg.norm(kinematics.position(trajectory[-1]) - target) < np.linalg.norm(
        kinematics.position(trajectory[0]) - target) - 0.5


def test_unreachable_corner_is_approached_without_blowing_up(ik, panda):
    target = np.array([0.75, 0.45, 0.75])
    trajectory = run(ik, lambda tick: target, 3000)
    assert_within_joint_limits(trajectory)
    assert np.linalg.norm(ToolKinematics(panda).position(trajectory[-1]) - target) < 0.05


def test_started_inside_the_margin_a_joint_only_moves_back(ik):
    start = np.asarray(CONFIG.home)
    start[3] = JOINTS.upper[3]  # the elbow fully stretched, inside the margin
    ik.reset(start)
    trajectory = run(ik, ADVERSARIAL["far behind"], 1500)
    assert_within_motion_limits(trajectory)
    assert (trajectory[:, 3] <= start[3]).all()
    others = np.arange(7) != 3
    assert (trajectory[:, others] >= LOWER[others]).all() and (trajectory[:, others] <= UPPER[others]).all()


@pytest.mark.parametrize("bad", [[np.nan, 0.5, 0.5], [0.5, np.inf, 0.5], [0.5, -np.inf, np.inf], [0.5, 0.5],
                                 [[0.5, 0.5, 0.5]]])
def test_rejects_malformed_targets_without_moving(ik, bad):
    for _ in range(10):
        ik.step([0.5, 0.1, 0.5])
    q, dq = ik.q, ik.dq
    with pytest.raises(ValueError):
        ik.step(bad)
    np.testing.assert_array_equal(ik.q, q)
    np.testing.assert_array_equal(ik.dq, dq)


def test_reset_starts_at_rest_and_validates(ik):
    for _ in range(10):
        ik.step([0.3, 0.3, 0.3])
    ik.reset(CONFIG.home)
    np.testing.assert_array_equal(ik.q, CONFIG.home)
    np.testing.assert_array_equal(ik.dq, np.zeros(7))
    with pytest.raises(ValueError):
        ik.reset([0.0] * 6)
    with pytest.raises(ValueError):
        ik.reset([np.nan] * 7)


def test_rejects_limits_that_do_not_fit_the_model(panda):
    joints = dataclasses.replace(JOINTS, max_velocity=[1.0] * 6)
    with pytest.raises(ValueError):
        DifferentialIK(panda.model, panda.tcp_site_id, joints, CONFIG.ik, DT, CONFIG.home)


@pytest.mark.parametrize("deceleration", [1.0, 7.5, 20.0])
def test_braking_speed_stops_in_time_and_is_nearly_tight(deceleration):
    for distance in np.concatenate([[0.0, 1e-9, 1e-6], np.geomspace(1e-5, 3.0, 200)]):
        speed = braking_speed(distance, deceleration, DT)
        assert speed <= np.sqrt(2 * deceleration * distance) + 1e-12
        assert speed >= np.sqrt(2 * deceleration * distance) - 2 * deceleration * DT
        travelled, velocity = speed * DT, speed
        while velocity > 0:
            velocity = max(velocity - deceleration * DT, 0.0)
            travelled += velocity * DT
        assert travelled <= distance * (1 + 1e-9) + 1e-15
    for distance in (1e-7, 5e-7, 1e-6):  # within one step's reach
        assert braking_speed(distance, 7.5, DT) == pytest.approx(distance / DT)
    assert braking_speed(-0.1, 7.5, DT) == 0.0


@pytest.mark.parametrize("name", ["far behind", "extremes every 150 ticks", "random jumps"])
def test_simulated_arm_stays_within_the_real_limits_under_adversarial_targets(ik, panda, name):
    panda.reset(CONFIG.home)
    targets = ADVERSARIAL[name]
    positions, velocities = [], []
    for tick in range(2000):
        panda.command(ik.step(targets(tick)))
        panda.step()
        positions.append(panda.joint_positions())
        velocities.append(panda.joint_velocities())
    positions, velocities = np.array(positions), np.array(velocities)
    assert (positions >= JOINTS.lower).all() and (positions <= JOINTS.upper).all()
    assert (np.abs(velocities) <= JOINTS.max_velocity).all()



@pytest.mark.parametrize("corner", [(0.75, 0.45, 0.15), (0.75, -0.45, 0.15), (0.25, 0.45, 0.75), (0.25, -0.45, 0.75)])
def test_after_a_corner_that_presses_joints_on_their_limits_the_tool_comes_back(ik, panda, corner):
    """Joints the solution pushes into their limits are solved around, so they cannot hold the tool far
    from a reachable target. Fed by the smoother as in the control loop, these corners once left the
    elbow and shoulder on their limits and the tool about 0.3 m off for good."""
    kinematics, held = ToolKinematics(panda), np.array([0.5, 0.0, 0.45])
    smoother = CartesianSmoother(CONFIG.cartesian, CONFIG.workspace, DT)
    smoother.reset(kinematics.position(ik.q))
    closest_to_a_limit = np.inf
    for target, ticks in ((held, 1000), (np.array(corner), 1000), (held, 3000)):
        smoother.track(target, np.zeros(3))
        for _ in range(ticks):
            q = ik.step(smoother.step())
            closest_to_a_limit = min(closest_to_a_limit, np.minimum(q - LOWER, UPPER - q).min())
    assert closest_to_a_limit < 1e-3  # it did press on a limit
    assert np.linalg.norm(kinematics.position(q) - held) < 5e-3
