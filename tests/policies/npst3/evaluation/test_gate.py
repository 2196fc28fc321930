"""The gate's rule: a candidate set replaces the shipped one only when better, never by trading geometry or checks."""

import pytest

from policies.npst3.evaluation.gate import GateVerdict, SetScore, format_gate, gate

STYLES = ("happy", "calm", "sad", "angry")
JUDGES = ("dtw", "laban", "forced-choice", "geometry")


def score(cells: dict[str, dict[str, float]] | None = None, failed_checks: int = 0) -> SetScore:
    """Every judge 0.5 on every style unless ``cells`` says otherwise; ``failed_checks`` of sad's checks missed."""
    diagonals = {judge: {style: 0.5 for style in STYLES} for judge in JUDGES}
    for judge, by_style in (cells or {}).items():
        diagonals[judge].update(by_style)
    checks = {style: {f"check{i}": not (style == "sad" and i < failed_checks) for i in range(8)} for style in STYLES}
    return SetScore(diagonals, checks)


def test_the_set_score_means_judges_over_styles_and_counts_checks():
    figures = score({"dtw": {"sad": 0.9}}, failed_checks=2)
    assert figures.judge_mean("dtw") == pytest.approx(0.6)
    assert figures.mean == pytest.approx((0.6 + 0.5 + 0.5 + 0.5) / 4)
    assert (figures.checks_met, figures.checks_total) == (30, 32)


def test_a_better_candidate_replaces_the_shipped_set():
    verdict = gate(score(), score({"dtw": {"sad": 0.8}}))
    assert verdict.replaces
    assert all(reason.startswith("met") for reason in verdict.reasons)


def test_a_tie_keeps_the_shipped_set():
    verdict = gate(score(), score())
    assert not verdict.replaces
    assert verdict.reasons[0].startswith("NOT met: judges' mean")


def test_a_gain_paid_for_with_geometry_is_refused():
    candidate = score({"dtw": {"sad": 1.0}, "laban": {"sad": 1.0}, "geometry": {"sad": 0.4}})
    assert candidate.mean > score().mean
    verdict = gate(score(), candidate)
    assert not verdict.replaces
    assert [r.startswith("met") for r in verdict.reasons] == [True, False, True]


def test_a_gain_paid_for_with_a_motion_check_is_refused():
    verdict = gate(score(), score({"dtw": {"sad": 1.0}}, failed_checks=1))
    assert not verdict.replaces
    assert "31 of 32 against 32 of 32" in verdict.reasons[2]


def test_sets_judged_differently_are_not_compared():
    fewer = SetScore({j: v for j, v in score().diagonals.items() if j != "laban"}, score().checks)
    with pytest.raises(ValueError, match="not judged alike"):
        gate(score(), fewer)
    no_geometry = SetScore({j: v for j, v in score().diagonals.items() if j != "geometry"}, score().checks)
    with pytest.raises(ValueError, match="geometry"):
        gate(no_geometry, no_geometry)


def test_the_report_shows_both_sets_and_the_verdict():
    text = format_gate(score(), score({"dtw": {"sad": 0.8}}), GateVerdict(True, ["met: x"]), ["sad"])
    assert "dtw             shipped" in text and "dtw             candidate" in text
    assert "80%" in text and "32/32" in text
    assert text.splitlines()[-1] == "verdict: the candidate (sad replaced) REPLACES the shipped set"
