import numpy as np
import pytest

from policies.cgda.dtw import dtw
from policies.npst3.evaluation.dtw_judge import banded_dtw, build_dtw_judge, speed_profiles
from policies.npst3.evaluation.parameters import DtwJudgeParameters
from policies.npst3.presets import CPU
from policies.npst3.style_data import style_set


def test_banded_dtw_matches_the_unconstrained_recursion_when_the_band_is_wide():
    rng = np.random.default_rng(0)
    queries, references = rng.random((3, 12)), rng.random((4, 12))
    banded = banded_dtw(queries, references, band=12)
    expected = np.array([[dtw(q, r) for r in references] for q in queries])
    np.testing.assert_allclose(banded, expected)
    assert np.all(banded_dtw(queries, references, band=1) >= banded - 1e-12)  # a narrower band never aligns better
    np.testing.assert_allclose(np.diag(banded_dtw(queries, queries, band=0)), 0.0)
    with pytest.raises(ValueError, match="sequences"):
        banded_dtw(queries, rng.random((2, 5)), band=2)


def test_a_burst_shifted_in_time_still_matches_within_the_band():
    base = np.zeros((1, 30))
    base[0, 10:13] = 5.0
    shifted = np.roll(base, 3, axis=1)
    assert banded_dtw(base, shifted, band=3)[0, 0] == 0.0
    assert banded_dtw(base, shifted, band=1)[0, 0] > 0.0


def test_speed_profiles_ignore_where_the_motion_is_and_how_it_is_turned():
    windows = np.cumsum(np.random.default_rng(1).normal(size=(5, 50, 3)), axis=1)
    turned = windows[:, :, [2, 0, 1]] * np.array([1.0, -1.0, 1.0]) + 40.0
    np.testing.assert_allclose(speed_profiles(turned), speed_profiles(windows))


def test_dtw_judge_tells_procedural_styles_apart():
    data = style_set(None, CPU)
    windows = {s: d.windows for s, d in data.items()}
    judge = build_dtw_judge({s: w[::2] for s, w in windows.items()}, DtwJudgeParameters())
    labels = [judge.costs(w[1::2]).argmin(1) for w in windows.values()]
    accuracy = np.mean(np.concatenate([label == i for i, label in enumerate(labels)]))
    assert accuracy > 0.6
    with pytest.raises(ValueError, match="no take windows"):
        build_dtw_judge({"calm": np.zeros((0, 50, 3))}, DtwJudgeParameters())
