import json

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.evaluation.evaluate import (
    EvaluationSettings,
    evaluate_styles,
    style_fidelity,
    velocity_profile_distance,
)
from policies.npst3.evaluation.report import format_evaluation
from policies.npst3.evaluation.shapes import evaluation_shapes
from policies.npst3.networks import Actor
from policies.npst3.presets import CPU
from policies.npst3.style_data import style_set


def _policies(styles: tuple[str, ...], net: Autoencoder) -> dict[str, Actor]:
    torch.manual_seed(0)
    policies = {}
    for style in styles:
        actor = Actor(CPU).eval()
        actor.info = {"style": style, "preset": CPU, "loss_network": net}
        actor.offset_limits_mm = (17.0,) * 50
        policies[style] = actor
    return policies


def test_velocity_distance():
    a = np.cumsum(np.ones((2, 50, 3)), axis=1)
    assert velocity_profile_distance(a, a) == 0.0
    assert velocity_profile_distance(a, 2 * a) > 1.0


def test_evaluation_judges_policies_beside_controls_and_formats_everything():
    net = Autoencoder(channels=8).eval()
    styles = ("happy", "calm", "sad", "angry")
    policies = _policies(styles, net)
    settings = EvaluationSettings(steps=50, path="ideal", sweep_path="ideal", strengths=(0.5,))
    evaluation = evaluate_styles(policies, style_set(None, CPU, styles), net, settings)
    assert set(evaluation.judges) == {"dtw", "laban", "forced-choice", "geometry"}
    assert set(evaluation.controls) == {"operator", "oscillator", "jitter"}
    for matrix in evaluation.judges.values():
        assert matrix.shape == (4, 5) and matrix.sum() == pytest.approx(4 * 6)  # 6 shapes x 1 window x 4 styles; none last
    np.testing.assert_allclose(np.diag(evaluation.controls["operator"]["forced-choice"]), 6 / 4)  # chance
    assert [s.strength for s in evaluation.strengths] == [0.5]
    figures = evaluation.figures["calm"]
    assert figures.content_mean_mm < 60 and figures.step_p99_ms > 0 and np.isnan(figures.recognised)
    text = format_evaluation(evaluation)
    for expected in ("Figure 28", "control jitter", "takes - best control", "no style", "Motion targets", "strength 0.50",
                     "held out", "path ideal"):
        assert expected in text
    report = evaluation.to_dict()
    json.dumps(report)
    assert set(report["judges"]) == {"held_out", "policies", "controls"} and report["confusion"] is None


def test_style_fidelity_and_bad_settings():
    net = Autoencoder(channels=8).eval()
    policy = _policies(("calm",), net)["calm"]
    shapes = dict(list(evaluation_shapes(60).items())[:2])
    figures, windows = style_fidelity(policy, style_set(None, CPU, ("calm",))["calm"].windows, net, shapes)
    assert windows.shape == (2, 50, 3) and set(figures.per_shape) == set(shapes)
    with pytest.raises(ValueError, match="unknown path"):
        EvaluationSettings(path="fast")
    with pytest.raises(ValueError, match="strengths"):
        EvaluationSettings(strengths=(0.0,))
    with pytest.raises(ValueError, match="at least 50"):
        EvaluationSettings(steps=10)
    with pytest.raises(ValueError, match="no demonstration"):
        evaluate_styles({"proud": policy}, style_set(None, CPU, ("calm",)), net)


def test_one_style_is_not_given_a_forced_choice_figure():
    net = Autoencoder(channels=8).eval()
    styles = ("happy", "calm", "sad", "angry")
    settings = EvaluationSettings(steps=50, path="ideal", sweep_path="ideal", strengths=(0.5,))
    evaluation = evaluate_styles(_policies(("sad",), net), style_set(None, CPU, styles), net, settings)
    assert evaluation.judges["forced-choice"].sum() == 0  # one output: nothing to choose between
    text = format_evaluation(evaluation)
    assert "forced-choice: not judged" in text and "(got sad)" in text and "Figure 28" not in text
    assert "dtw: diagonal" in text and "forced-choice: diagonal" not in text
