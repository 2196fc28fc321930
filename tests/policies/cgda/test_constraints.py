import math

import numpy as np

from policies.cgda.config import ConstraintConfig, SpatialConstraintConfig, VelocityConstraintConfig
from policies.cgda.constraints import JointStep, SpatialBox, build_constraints, dilated_box

BOUNDS = (np.array([0.6, -0.9, 0.25]), np.array([0.6, 0.0, 0.8]))


def test_spatial_box_is_dilated_on_every_side():
    lower, upper = dilated_box(*BOUNDS, 0.1)
    assert np.allclose(lower, [0.5, -1.0, 0.15]) and np.allclose(upper, [0.7, 0.1, 0.9])


def test_spatial_box_checks_the_waypoint_or_the_whole_path():
    box = SpatialBox(*dilated_box(*BOUNDS, 0.1))
    path = np.array([[0.0, -0.3, 0.0], [0.62, -0.3, 0.5]])
    assert box.allows(path)
    assert not SpatialBox(box.lower, box.upper, whole_path=True).allows(path)
    assert not box.allows(np.array([[0.9, -0.3, 0.5]]))


def test_velocity_constraint_limits_every_joint_change():
    step = JointStep(math.radians(30))
    assert step.allows(np.zeros(3), np.radians([29.0, -29.0, 0.0]))
    assert not step.allows(np.zeros(3), np.radians([0.0, 31.0, 0.0]))


def test_build_constraints_from_config_counts_rejections():
    config = ConstraintConfig(spatial=SpatialConstraintConfig(enabled=True, dilation=0.05),
                              velocity=VelocityConstraintConfig(enabled=True, max_step_deg=10.0), death_penalty=1e6)
    constraints = build_constraints(config, BOUNDS)
    assert constraints.death_penalty == 1e6 and not constraints.empty
    assert not constraints.allows_joints(np.zeros(3), np.radians([20.0, 0, 0]))
    assert not constraints.allows_path(np.array([[0.0, 0.0, 0.0]]))
    assert constraints.rejected == 2
    assert build_constraints(ConstraintConfig(), BOUNDS).empty
