import numpy as np
import pytest

from policies.npst3.evaluation.laban_judge import build_laban_judge, effort_descriptors
from policies.npst3.evaluation.parameters import LabanJudgeParameters

PARAMETERS = LabanJudgeParameters()


def test_a_steady_straight_stroke_is_direct_and_free_of_jerk():
    t = np.arange(50, dtype=np.float64)
    line = np.stack([3.0 * t, 4.0 * t, 0 * t], axis=1)[None]
    weight, time, space, flow = effort_descriptors(line, PARAMETERS)[0]
    assert weight == pytest.approx(25.0) and time == pytest.approx(0.0) and flow == pytest.approx(0.0)
    assert space == pytest.approx(1.0)
    back_and_forth = np.stack([10 * np.sin(t / 3), 0 * t, 0 * t], axis=1)[None]
    assert effort_descriptors(back_and_forth, PARAMETERS)[0, 2] < 0.2
    assert effort_descriptors(np.zeros((1, 50, 3)), PARAMETERS)[0, 2] == 1.0  # still: not wandering
    with pytest.raises(ValueError, match="windows"):
        effort_descriptors(np.zeros((50, 3)), PARAMETERS)


def test_laban_judge_picks_the_style_with_the_nearest_effort():
    rng = np.random.default_rng(0)
    gentle = np.cumsum(rng.normal(0, 1, (20, 50, 3)), axis=1)
    violent = np.cumsum(rng.normal(0, 10, (20, 50, 3)), axis=1)
    judge = build_laban_judge({"calm": gentle[:10], "angry": violent[:10]}, PARAMETERS)
    assert np.all(judge.costs(gentle[10:]).argmin(1) == 0)
    assert np.all(judge.costs(violent[10:]).argmin(1) == 1)
    turned = violent[10:, :, [1, 2, 0]] - 100.0
    np.testing.assert_allclose(judge.costs(turned), judge.costs(violent[10:]))
