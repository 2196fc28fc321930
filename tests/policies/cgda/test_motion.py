import numpy as np

from policies.cgda.motion import JointMotion, MotionLimits
from service.robots.teo import TeoBackend, TeoConfig


def _motion(robot: TeoBackend) -> JointMotion:
    config = robot.config
    indices = config.search_indices()
    limits = config.limits
    return JointMotion(robot, indices, MotionLimits(np.array(limits.max_velocity)[indices],
                                                    np.array(limits.max_acceleration)[indices],
                                                    np.array(limits.max_jerk)[indices]))


def test_ruckig_move_reaches_the_waypoint_on_a_straight_joint_line():
    robot = TeoBackend(TeoConfig())
    motion = _motion(robot)
    samples = []
    target = np.array([1.2, 0.4, 0.8])
    result = motion.move(target, on_step=lambda: samples.append(robot.search_positions()))
    assert np.allclose(robot.search_positions(), target, atol=2e-3)
    assert result.trajectory_s > 0 and result.duration_s >= result.trajectory_s - robot.timestep
    assert result.duration_s <= result.trajectory_s + motion.limits.settle_s + robot.timestep
    # within the velocity limit, and (phase synchronised) along the straight line from start to target
    samples = np.array(samples)
    assert np.max(np.abs(np.diff(samples, axis=0))) / robot.timestep <= 1.0 * 1.05
    direction = target / np.linalg.norm(target)
    off_line = samples - np.outer(samples @ direction, direction)
    assert np.max(np.linalg.norm(off_line, axis=1)) < 5e-3
    assert len(result.tool_points) == len(samples)
    untouched = [i for i in range(robot.joint_count) if i not in robot.config.search_indices()]
    assert np.allclose(robot.joint_positions()[untouched], 0.0, atol=1e-3)
