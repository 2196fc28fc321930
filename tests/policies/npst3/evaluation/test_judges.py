
from dataclasses import replace

import numpy as np
import pytest

from policies.npst3.evaluation.judges import (
    JUDGE_NAMES,
    OpenSetJudge,
    build_judge,
    cross_fitted_costs,
    diagonal,
    fit_judges,
    judge_confusion,
    none_share,
)
from policies.npst3.evaluation.parameters import JUDGE_PARAMETERS, DtwJudgeParameters, JudgeParameters
from policies.npst3.presets import CPU
from policies.npst3.style_data import style_set
from tests.helpers import SHARED_DATA

TAKES = SHARED_DATA / "npst3-styles"


def _procedural() -> dict[str, np.ndarray]:
    return {s: d.windows for s, d in style_set(None, CPU).items()}


def test_judges_are_cross_fitted_and_tell_procedural_styles_apart():
    judges = fit_judges(_procedural())
    assert set(judges.judges) == set(JUDGE_NAMES) == set(judges.held_out)
    for name, matrix in judges.held_out.items():
        assert matrix.shape == (4, 5)  # the last column: recognised as no style
        assert np.trace(matrix) / matrix.sum() > 0.5, name  # chance: 0.25


def test_the_same_motion_offered_for_every_style_scores_chance_under_forced_choice():
    windows = _procedural()
    judges = fit_judges(windows)
    same = {s: windows["calm"][:8] for s in windows}
    forced = judges.confusions(same)["forced-choice"]
    np.testing.assert_allclose(diagonal(forced), 0.25)
    nearest = judges.confusions(same)["laban"]
    np.testing.assert_allclose(nearest.sum(axis=1), 8)
    assert np.mean(diagonal(nearest)) == pytest.approx(0.25)  # each window is one label, whatever it is meant as


def test_a_subset_of_styles_is_judged_among_all_and_chosen_among_itself():
    windows = _procedural()
    judges = fit_judges(windows)
    subset = judges.confusions({"sad": windows["sad"][:6], "calm": windows["calm"][:6]})
    offered = [judges.styles.index(s) for s in ("calm", "sad")]
    others = [i for i in range(4) if i not in offered]
    assert subset["dtw"][others].sum() == 0 and subset["dtw"][offered[0]].sum() == 6  # rows not offered: empty
    forced = subset["forced-choice"]
    assert forced[np.ix_(offered, others)].sum() == 0 and forced[offered[0]].sum() == pytest.approx(6)
    assert judges.confusions({"calm": windows["calm"][:6]})["forced-choice"].sum() == 0  # one output: no choice


def test_motion_unlike_every_take_is_recognised_as_no_style_and_takes_mostly_are_not():
    windows = _procedural()
    judges = fit_judges(windows)
    closed = fit_judges(windows, replace(JUDGE_PARAMETERS, reject_quantile=None))
    # A take window shaken by 40 mm per sample: far faster and more erratic than any procedural style.
    shaken = windows["calm"][:8] + np.random.default_rng(0).normal(0, 40.0, windows["calm"][:8].shape)
    for name in ("dtw", "laban", "geometry"):
        judge = judges.judges[name]
        assert isinstance(judge, OpenSetJudge), name
        matrix = judges.confusions({"calm": shaken})[name]
        assert matrix[judges.styles.index("calm"), -1] == 8, name  # every shaken window: none
        assert none_share(matrix)[judges.styles.index("calm")] == 1.0 and np.isnan(none_share(matrix)[0]), name
        # Of the take windows given their own style, at most 1 - 0.95 (and one for the quantile's rounding)
        # are turned away; a window nearer another style may be turned away by that style's threshold.
        drop = diagonal(closed.held_out[name]) - diagonal(judges.held_out[name])
        assert np.all((drop >= 0) & (drop <= 0.05 + 1 / judges.held_out[name].sum(axis=1))), name
    assert judges.confusions({"calm": shaken})["forced-choice"][:, -1].sum() == 0  # it gives a style, always


def test_the_thresholds_are_the_quantile_of_each_styles_own_held_out_costs():
    windows = _procedural()
    parameters = replace(JUDGE_PARAMETERS, reject_quantile=0.5)
    judge = fit_judges(windows, parameters).judges["laban"]
    assert isinstance(judge, OpenSetJudge)
    costs = cross_fitted_costs("laban", windows, parameters)
    for k, style in enumerate(windows):
        own = costs[style][:, k]
        assert judge.thresholds[k] == pytest.approx(np.median(own))
    closed = fit_judges(windows, replace(JUDGE_PARAMETERS, reject_quantile=None))
    assert not isinstance(closed.judges["laban"], OpenSetJudge)
    assert all(m[:, -1].sum() == 0 for m in closed.held_out.values())  # nothing turned away


def test_bad_input_is_refused():
    windows = _procedural()
    judge = build_judge("dtw", windows, JUDGE_PARAMETERS)
    with pytest.raises(ValueError, match="does not know"):
        judge_confusion(judge, {"proud": windows["calm"]})
    with pytest.raises(ValueError, match="as many windows"):
        judge_confusion(build_judge("forced-choice", windows, JUDGE_PARAMETERS),
                        {s: w[:3 + i] for i, (s, w) in enumerate(windows.items())})
    with pytest.raises(ValueError, match="unknown judge"):
        build_judge("reward", windows, JUDGE_PARAMETERS)
    with pytest.raises(ValueError, match="two styles"):
        fit_judges({"calm": windows["calm"]})
    with pytest.raises(ValueError, match="folds"):
        JudgeParameters(folds=1)
    with pytest.raises(ValueError, match="neighbours"):
        DtwJudgeParameters(neighbours=0)
    with pytest.raises(ValueError, match="reject_quantile"):
        JudgeParameters(reject_quantile=0.0)


@pytest.mark.skipif(not TAKES.is_dir(), reason=f"the recorded style takes are not here ({TAKES})")
def test_every_judge_recognises_held_out_take_windows_well_above_chance():
    data = style_set(TAKES, CPU, ("happy", "calm", "sad", "angry"))
    judges = fit_judges({s: d.windows for s, d in data.items()})
    for name, matrix in judges.held_out.items():
        assert np.trace(matrix) / matrix.sum() > 0.6, name
