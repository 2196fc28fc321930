"""``npst eval styles``: run each style policy online, as the daemon does, on fixed content shapes.

For every style it reports content fidelity (mean and max distance between the robot targets and
the operator's, endpoint error at window ends), the style loss and the velocity-profile distance to
the demonstration, and how a classifier trained on the demonstrations labels the generated motion
(confusion matrix laid out as the thesis' Figure 28). The operator's own motion is evaluated the
same way, as the no-style baseline. The robot is an ideal tracker: it reaches each target in 0.1 s.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
import torch

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.evaluation.classifier import ClassifierEnsemble, confusion_matrix, cross_fitted_classifier, format_confusion
from policies.npst3.losses import style_loss
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.evaluation.shapes import EVAL_STEPS, evaluation_shapes, validation_shapes
from policies.npst3.style_data import StyleData
from policies.npst3.trajectories import cut_windows

CLASSIFIER_SEEDS = 10  # per time fold: with 3, ensembles of other seeds moved happy by up to 19 points (75-94 %)


@dataclass
class OnlineRun:
    targets_mm: np.ndarray  # (T, 3) absolute robot targets (index 0: the start)
    window_end_errors_mm: list[float]
    step_seconds: list[float]
    policy_seconds: list[float]


def run_online(policy: Actor, operator_mm: np.ndarray, window_steps: int = 50) -> OnlineRun:
    """Drive ``OnlineStyleTransfer`` with an operator trajectory and an ideal tracking robot."""
    online = OnlineStyleTransfer(policy, window_steps=window_steps)
    robot = operator_mm[0].copy()
    online.reset(operator_mm[0] / 1000.0, robot / 1000.0)
    targets, ends, step_s, policy_s = [robot.copy()], [], [], []
    content = torch.zeros(1, window_steps, 3)
    for t in range(1, len(operator_mm)):
        start = time.perf_counter()
        robot = online.step(operator_mm[t] / 1000.0, robot / 1000.0) * 1000.0
        step_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        with torch.no_grad():
            policy(content, content)
        policy_s.append(time.perf_counter() - start)
        targets.append(robot.copy())
        if len(online.window_generated) == window_steps:
            ends.append(float(np.linalg.norm(robot - operator_mm[t])))
    return OnlineRun(np.asarray(targets), ends, step_s, policy_s)


def velocity_profile_distance(windows_a: np.ndarray, windows_b: np.ndarray) -> float:
    """1-D Wasserstein distance between the speed distributions (mm per step) of two window sets."""
    speeds = [np.sort(np.linalg.norm(np.diff(w, axis=1), axis=2).ravel()) for w in (windows_a, windows_b)]
    quantiles = np.linspace(0, 1, 201)
    return float(np.mean(np.abs(np.quantile(speeds[0], quantiles) - np.quantile(speeds[1], quantiles))))


@torch.no_grad()
def mean_style_loss(loss_network: Autoencoder, windows: np.ndarray, demonstrations: np.ndarray) -> float:
    as_tensor = lambda x: torch.as_tensor(x, dtype=torch.float32)  # noqa: E731
    generated = loss_network.features(as_tensor(windows))
    demo = loss_network.features(as_tensor(demonstrations))
    losses = [style_loss(demo, g.expand_as(demo)).mean() for g in generated]
    return float(torch.stack(losses).mean())


@dataclass
class StyleFigures:
    style: str
    content_mean_mm: float
    content_max_mm: float
    endpoint_mm: float
    style_loss: float
    velocity_distance_mm: float
    recognised: float  # fraction of generated windows labelled as this style
    step_p50_ms: float
    step_p99_ms: float
    policy_p99_ms: float
    per_shape: dict[str, dict[str, float]] = field(default_factory=dict)


@dataclass
class StyleEvaluation:
    figures: dict[str, StyleFigures]
    baseline: dict[str, dict[str, float]]  # the operator's own motion against each style
    confusion: np.ndarray
    baseline_confusion: np.ndarray
    styles: tuple[str, ...]
    classifier_held_out_accuracy: float

    def to_dict(self) -> dict:
        return {"figures": {k: asdict(v) for k, v in self.figures.items()}, "baseline": self.baseline,
                "confusion": self.confusion.tolist(), "baseline_confusion": self.baseline_confusion.tolist(),
                "styles": list(self.styles), "classifier_held_out_accuracy": self.classifier_held_out_accuracy}


def fit_classifier(style_data: dict[str, StyleData], seed: int = 0) -> tuple[ClassifierEnsemble, float]:
    """The cross-fitted classifier of the demonstrations, and its held-out accuracy on them."""
    classifier = cross_fitted_classifier({s: d.windows for s, d in style_data.items()},
                                         seeds=tuple(range(seed, seed + CLASSIFIER_SEEDS)))
    return classifier, classifier.held_out_accuracy


def style_fidelity(policy: Actor, demonstrations: np.ndarray, loss_network: Autoencoder,
                   shapes: dict[str, np.ndarray] | None = None) -> tuple[StyleFigures, np.ndarray]:
    """Content fidelity, style loss, velocity distance and timing of one policy (not recognisability)."""
    shapes = shapes or evaluation_shapes()
    per_shape, all_windows, distances, ends, step_s, policy_s = {}, [], [], [], [], []
    for name, operator in shapes.items():
        run = run_online(policy, operator)
        distance = np.linalg.norm(run.targets_mm - operator, axis=1)
        windows = cut_windows(run.targets_mm, 50, 50)
        per_shape[name] = {"content_mean_mm": float(distance.mean()), "content_max_mm": float(distance.max()),
                           "endpoint_mm": float(np.mean(run.window_end_errors_mm)) if run.window_end_errors_mm else 0.0}
        distances.append(distance)
        ends += run.window_end_errors_mm
        step_s += run.step_seconds
        policy_s += run.policy_seconds
        all_windows.append(windows)
    windows = np.concatenate(all_windows)
    distance = np.concatenate(distances)
    figures = StyleFigures(
        style=str(policy.info.get("style", "?")), content_mean_mm=float(distance.mean()),
        content_max_mm=float(distance.max()), endpoint_mm=float(np.mean(ends)) if ends else 0.0,
        style_loss=mean_style_loss(loss_network, windows, demonstrations),
        velocity_distance_mm=velocity_profile_distance(windows, demonstrations), recognised=float("nan"),
        step_p50_ms=1e3 * float(np.percentile(step_s, 50)), step_p99_ms=1e3 * float(np.percentile(step_s, 99)),
        policy_p99_ms=1e3 * float(np.percentile(policy_s, 99)), per_shape=per_shape)
    return figures, windows


def evaluate_styles(policies: dict[str, Actor], style_data: dict[str, StyleData], loss_network: Autoencoder,
                    seed: int = 0, steps: int = EVAL_STEPS, validation: bool = False) -> StyleEvaluation:
    """``validation``: on :func:`validation_shapes` instead of :func:`content_shapes`."""
    styles = tuple(policies)
    missing = [s for s in styles if s not in style_data]
    if missing:
        raise ValueError(f"no demonstration for style(s) {', '.join(missing)}")
    classifier, held_out = fit_classifier({s: style_data[s] for s in styles}, seed)
    shapes = validation_shapes(steps) if validation else evaluation_shapes(steps)
    operator_windows = np.concatenate([cut_windows(op, 50, 50) for op in shapes.values()])
    figures, true, predicted = {}, [], []
    for index, style in enumerate(styles):
        figure, windows = style_fidelity(policies[style], style_data[style].windows, loss_network, shapes)
        labels = classifier.predict(windows)
        figure.recognised = float(np.mean(labels == index))
        figures[style] = figure
        true.append(np.full(len(labels), index))
        predicted.append(labels)
    baseline = {style: {"style_loss": mean_style_loss(loss_network, operator_windows, style_data[style].windows),
                        "velocity_distance_mm": velocity_profile_distance(operator_windows, style_data[style].windows)}
                for style in styles}
    operator_labels = classifier.predict(operator_windows)
    baseline_confusion = np.zeros((len(styles), len(styles)), dtype=np.int64)
    for index in range(len(styles)):
        baseline_confusion[index] = np.bincount(operator_labels, minlength=len(styles))
    return StyleEvaluation(figures, baseline, confusion_matrix(np.concatenate(true), np.concatenate(predicted),
                                                               len(styles)),
                           baseline_confusion, styles, held_out)


def format_evaluation(evaluation: StyleEvaluation) -> str:
    header = (f"{'style':8} {'content mean':>13} {'max':>8} {'endpoint':>9} {'style loss':>11} "
              f"{'(operator)':>11} {'vel. dist':>10} {'(operator)':>11} {'recognised':>11} {'step p99':>9}")
    lines = ["NPST3 style evaluation (online, ideal tracking robot; distances in mm, speeds in mm per 0.1 s)",
             header]
    for style, f in evaluation.figures.items():
        b = evaluation.baseline[style]
        lines.append(f"{style:8} {f.content_mean_mm:13.1f} {f.content_max_mm:8.1f} {f.endpoint_mm:9.1f} "
                     f"{f.style_loss:11.4f} {b['style_loss']:11.4f} {f.velocity_distance_mm:10.2f} "
                     f"{b['velocity_distance_mm']:11.2f} {100 * f.recognised:10.0f}% {f.step_p99_ms:7.2f}ms")
    lines.append(f"classifier held-out accuracy on the demonstrations: {100 * evaluation.classifier_held_out_accuracy:.0f}%")
    lines.append("")
    lines.append(format_confusion(evaluation.confusion, evaluation.styles,
                                  "Style recognition of the generated motion (cf. thesis Figure 28: 55% by 73 volunteers)"))
    lines.append("")
    lines.append(format_confusion(evaluation.baseline_confusion, evaluation.styles,
                                  "Baseline: the operator's unstyled motion, for every intended style"))
    return "\n".join(lines)
