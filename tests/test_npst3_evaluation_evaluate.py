import numpy as np
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.evaluation.evaluate import evaluate_styles, format_evaluation, run_online, velocity_profile_distance
from policies.npst3.evaluation.shapes import evaluation_shapes, validation_shapes
from policies.npst3.networks import Actor
from policies.npst3.presets import CPU
from policies.npst3.style_data import style_set


def test_content_shapes_include_the_thesis_three():
    shapes = evaluation_shapes(60)
    assert {"line", "sine", "square"} <= set(shapes)
    assert all(s.shape == (60, 3) for s in shapes.values())


def test_validation_shapes_differ_from_the_evaluation_shapes():
    evaluation, validation = evaluation_shapes(60), validation_shapes(60)
    assert len(validation) >= len(evaluation) and all(s.shape == (60, 3) for s in validation.values())
    for shape in validation.values():
        assert all(not np.allclose(shape, other) for other in evaluation.values())


def test_velocity_distance():
    a = np.cumsum(np.ones((2, 50, 3)), axis=1)
    assert velocity_profile_distance(a, a) == 0.0
    assert velocity_profile_distance(a, 2 * a) > 1.0


def test_evaluation_runs_online_and_formats():
    torch.manual_seed(0)
    net = Autoencoder(channels=8).eval()
    policies = {}
    for style in ("calm", "angry"):
        actor = Actor(CPU).eval()
        actor.info = {"style": style, "preset": CPU, "loss_network": net}
        policies[style] = actor
    run = run_online(policies["calm"], evaluation_shapes(60)["line"])
    assert run.targets_mm.shape == (60, 3) and len(run.window_end_errors_mm) == 1
    evaluation = evaluate_styles(policies, style_set(None, CPU, ("calm", "angry")), net, steps=60)
    text = format_evaluation(evaluation)
    assert "Figure 28" in text and "calm" in text
    figures = evaluation.figures["calm"]
    assert figures.content_mean_mm < 60 and figures.step_p99_ms > 0
    assert evaluation.confusion.sum() == 2 * 6  # 6 shapes x 1 window x 2 styles
    assert set(evaluation.to_dict()) >= {"figures", "confusion", "classifier_held_out_accuracy"}
