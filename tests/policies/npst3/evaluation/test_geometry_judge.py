import numpy as np
import pytest

from policies.npst3.evaluation.geometry_judge import build_geometry_judge, geometry_descriptors
from policies.npst3.evaluation.parameters import GeometryJudgeParameters

PARAMETERS = GeometryJudgeParameters()
T = np.arange(50, dtype=np.float64)


def _circle(radius: float, step_rad: float) -> np.ndarray:
    return np.stack([radius * np.cos(step_rad * T), radius * np.sin(step_rad * T), 0 * T], axis=1)


def test_turning_and_thickness_of_known_paths():
    line = np.stack([3.0 * T, 4.0 * T, 0 * T], axis=1)
    back_and_forth = np.stack([5.0 * (T % 2), 0 * T, 0 * T], axis=1)
    helix = _circle(20.0, 0.3) + np.stack([0 * T, 0 * T, 20 * np.sin(0.07 * T)], axis=1)
    d = geometry_descriptors(np.stack([line, back_and_forth, _circle(20.0, 0.3), helix]), PARAMETERS)
    assert d[0] == pytest.approx([0.0, 0.0], abs=1e-6)
    assert d[1, 0] == pytest.approx(np.pi)
    assert d[2, 0] == pytest.approx(0.3) and d[2, 1] == pytest.approx(0.0, abs=1e-6)
    assert 0.2 < d[3, 1] < 1.0
    assert geometry_descriptors(np.zeros((1, 50, 3)), PARAMETERS)[0] == pytest.approx([0.0, 0.0])  # still
    with pytest.raises(ValueError, match="windows"):
        geometry_descriptors(np.zeros((50, 3)), PARAMETERS)
    with pytest.raises(ValueError, match="positive"):
        GeometryJudgeParameters(min_step_mm=0.0)


def test_geometry_judge_ignores_size_orientation_and_place_but_not_shape():
    rng = np.random.default_rng(0)
    wandering = np.cumsum(rng.normal(0, 1, (20, 50, 3)), axis=1)  # turns about pi/2 a step, in 3 D
    sweeping = np.stack([_circle(30.0, 0.1) + rng.normal(0, 0.05, (50, 3)) for _ in range(20)])
    judge = build_geometry_judge({"angry": wandering[:10], "calm": sweeping[:10]}, PARAMETERS)
    assert np.all(judge.costs(wandering[10:]).argmin(1) == 0)
    assert np.all(judge.costs(sweeping[10:]).argmin(1) == 1)
    rotation = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    moved = 7.0 * wandering[10:] @ rotation.T + 100.0
    np.testing.assert_allclose(judge.costs(moved), judge.costs(wandering[10:]), atol=1e-9)
    with pytest.raises(ValueError, match="no take windows"):
        build_geometry_judge({"angry": wandering[:0]}, PARAMETERS)
