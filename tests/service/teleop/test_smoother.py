import numpy as np

from service.config import CartesianLimits, Workspace
from service.teleop.smoother import CartesianSmoother

DT = 0.001
LIMITS = CartesianLimits()
BOX = Workspace()


def run(smoother, steps):
    positions = [smoother.step().copy() for _ in range(steps)]
    return np.array(positions)


def derivatives(positions):
    velocity = np.diff(positions, axis=0) / DT
    acceleration = np.diff(velocity, axis=0) / DT
    return velocity, acceleration


def test_reaches_a_target_within_cartesian_limits():
    smoother = CartesianSmoother(LIMITS, BOX, DT)
    smoother.reset(np.array([0.4, 0.0, 0.4]))
    smoother.track(np.array([0.7, 0.3, 0.6]), np.zeros(3))
    positions = run(smoother, 2000)
    assert np.allclose(positions[-1], [0.7, 0.3, 0.6], atol=1e-6)
    velocity, acceleration = derivatives(positions)
    assert np.abs(velocity).max() <= LIMITS.max_velocity * 1.001
    assert np.abs(acceleration).max() <= LIMITS.max_acceleration * 1.01


def test_never_leaves_the_workspace_even_with_outward_velocity():
    smoother = CartesianSmoother(LIMITS, BOX, DT)
    smoother.reset(np.array([0.5, 0.0, 0.4]))
    rng = np.random.default_rng(0)
    positions = []
    for _ in range(40):
        smoother.track(rng.uniform(-3, 3, 3), rng.uniform(-5, 5, 3))
        positions.append(run(smoother, 50))
    positions = np.concatenate(positions)
    assert np.all(positions >= np.array(BOX.min) - 1e-12)
    assert np.all(positions <= np.array(BOX.max) + 1e-12)


def test_hold_brings_a_moving_setpoint_to_rest_smoothly():
    smoother = CartesianSmoother(LIMITS, BOX, DT)
    smoother.reset(np.array([0.3, -0.3, 0.4]))
    smoother.track(np.array([0.7, 0.3, 0.6]), np.array([0.5, 0.5, 0.0]))
    run(smoother, 150)
    assert np.abs(smoother.velocity).max() > 0.1
    smoother.hold()
    positions = run(smoother, 1000)
    assert smoother.at_rest
    _, acceleration = derivatives(positions)
    assert np.abs(acceleration).max() <= LIMITS.max_acceleration * 1.01


def test_a_ruckig_error_brakes_within_the_acceleration_limit():
    smoother = CartesianSmoother(LIMITS, BOX, DT)
    smoother.reset(np.array([0.3, -0.3, 0.4]))
    smoother.track(np.array([0.7, 0.3, 0.6]), np.zeros(3))
    before = run(smoother, 120)
    assert np.abs(smoother.velocity).max() > 0.5
    smoother.track(np.full(3, np.nan), np.zeros(3))  # Ruckig refuses this input
    after = run(smoother, 600)
    assert smoother.recoveries >= 1 and smoother.at_rest
    _, acceleration = derivatives(np.concatenate([before[-3:], after]))
    assert np.abs(acceleration).max() <= LIMITS.max_acceleration * 1.01


def test_velocity_hints_only_feed_forward_towards_the_target():
    smoother = CartesianSmoother(LIMITS, BOX, DT)
    smoother.reset(np.array([0.5, 0.0, 0.4]))
    positions = []
    for _ in range(100):  # a held target with a hint that points away from nowhere
        smoother.track(np.array([0.5, 0.0, 0.4]), np.array([0.0, 1.0, -1.0]))
        positions.append(run(smoother, 20))
    assert np.abs(np.concatenate(positions) - [0.5, 0.0, 0.4]).max() < 1e-9
    # a jump with a fast hint along it: past the target by at most about half the distance to go, then back
    smoother.track(np.array([0.6, 0.0, 0.4]), np.array([1.5, 0.0, 0.0]))
    positions = run(smoother, 1500)
    assert positions[:, 0].max() < 0.6 + 0.055 and np.allclose(positions[-1], [0.6, 0.0, 0.4], atol=1e-6)
