import numpy as np
import pytest

from policies.cgda.wax import WaxCircle


def test_wax_goals_go_once_round_a_30_cm_circle():
    wax = WaxCircle()
    action = wax.action()
    assert action.n == wax.config.goals
    radii = np.linalg.norm(action.goals - wax.centre, axis=1)
    assert np.allclose(radii, 0.15)
    assert np.allclose(action.goals[-1], action.start)  # one whole revolution
    assert np.allclose(action.goals[:, 0], wax.centre[0])  # in a vertical plane facing the robot
    assert action.goals.shape[1] == wax.feature_count == 3


def test_wax_state_is_the_last_tool_position():
    wax = WaxCircle()
    path = np.array([[0.0, 0.0, 0.0], [0.5, -0.4, 0.5]])
    assert np.allclose(wax.features(wax.advance(wax.empty(), path)), [0.5, -0.4, 0.5])
    lower, upper = wax.bounds()
    assert np.allclose(upper - lower, [0.0, 0.3, 0.3])
    assert np.all(np.isnan(wax.empty()))
    assert wax.point(np.pi / 2)[0] == pytest.approx(wax.centre + [0, 0, 0.15])


def test_wax_runs_its_own_stop_rule_and_pso_velocity_clamp():
    from policies.cgda.config import OptimizerConfig, WaxConfig
    from policies.cgda.wax import wax_optimizer

    paint = OptimizerConfig()
    wax = wax_optimizer(paint, WaxConfig())
    assert wax.stop.tolerance == 0.005 and wax.stop.max_generations == 100
    assert wax.pso.velocity_clamp * 115 == pytest.approx(5.0)  # 5 deg of the [-15, 100] deg box per step
    assert paint.pso.velocity_clamp == 1.0 and wax.sst == paint.sst and wax.name == paint.name
