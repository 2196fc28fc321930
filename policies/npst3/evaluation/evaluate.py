"""``npst eval styles``: every style policy run online on fixed operator shapes, as the daemon runs it,
and judged beside controls that carry no style.

For each style, on the executed end effector of the chosen path (:mod:`.rollout`):

- the judges' confusion matrices (:mod:`.judges`; DTW, Laban Effort, forced choice), with their
  held-out accuracy on the takes, and the same judges on the controls (:mod:`.controls`), each
  control scored as if it were each style in turn;
- the motion targets (:mod:`.motion_targets`), at strength 1 and at lower strengths;
- as diagnostics: content fidelity, the style loss and velocity-profile distance to the demonstration,
  and the kinematic classifier's confusion (it reads what the cpu reward reads, so it is no judge).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np
import torch

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.evaluation.classifier import ClassifierEnsemble, confusion_matrix, cross_fitted_classifier
from policies.npst3.evaluation.controls import CONTROL_NAMES, make_control, offset_box_mm
from policies.npst3.evaluation.intent_use import IntentUse, intent_use
from policies.npst3.evaluation.judges import FittedJudges, fit_judges
from policies.npst3.evaluation.motion_targets import MotionFigures, RunFigures, limit_per_step, pool, run_figures
from policies.npst3.evaluation.operator_use import OperatorUse, operator_use
from policies.npst3.evaluation.parameters import JUDGE_PARAMETERS, JudgeParameters
from policies.npst3.evaluation.rollout import MODES, Rollout, Stepper, roll_out
from policies.npst3.evaluation.shapes import EVAL_STEPS, evaluation_shapes, validation_shapes
from policies.npst3.losses import style_loss
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.rest_fade import RestFadeConfig
from policies.npst3.style_data import StyleData
from policies.npst3.trajectories import cut_windows

CLASSIFIER_SEEDS = 10  # per time fold: fewer leave the ensemble's labels at the mercy of its seeds
WINDOW = 50  # samples per judged window (5 s)


@dataclass(frozen=True)
class EvaluationSettings:
    steps: int = EVAL_STEPS  # samples per shape (10 Hz)
    path: str = "daemon"  # how the policies at strength 1 and the controls reach the robot (rollout.MODES)
    sweep_path: str = "smoother"  # the same for the lower strengths (and seeds): cheaper
    strengths: tuple[float, ...] = (0.25, 0.5, 0.75)
    validation: bool = False  # on the validation shapes (for choosing) instead of the evaluation shapes
    classifier: bool = False  # also fit the kinematic classifier, a diagnostic (about half a minute)
    seed: int = 0  # the classifier's first seed
    rest_fade: bool = False  # run the policies with the daemon's rest fade on (policies/npst3/rest_fade.py)

    @property
    def rest(self) -> RestFadeConfig:
        return RestFadeConfig(enabled=self.rest_fade)

    def __post_init__(self) -> None:
        if self.steps < WINDOW:
            raise ValueError(f"steps must be at least {WINDOW} (one 5 s window), got {self.steps}")
        for path in (self.path, self.sweep_path):
            if path not in MODES:
                raise ValueError(f"unknown path {path!r} (use one of {', '.join(MODES)})")
        if any(not 0.0 < s <= 1.0 for s in self.strengths):
            raise ValueError(f"strengths must be in (0, 1], got {self.strengths}")

    def shapes(self) -> dict[str, np.ndarray]:
        return validation_shapes(self.steps) if self.validation else evaluation_shapes(self.steps)


@dataclass
class ShapeRuns:
    """One policy (or control) over every shape."""

    rollouts: list[Rollout]
    runs: list[RunFigures]
    windows: np.ndarray  # (N, WINDOW, 3) consecutive windows of the executed motion, relative

    @property
    def step_seconds(self) -> np.ndarray:
        return np.concatenate([r.step_seconds for r in self.rollouts])


def run_shapes(make_stepper: Callable[[int], Stepper], shapes: dict[str, np.ndarray], path: str,
               strength: float = 1.0, limit_source: object = None, fallback_limit_mm: float = float("inf")) -> ShapeRuns:
    """``make_stepper(i)`` for the i-th shape, rolled out along it; ``limit_source``: what the offset
    limit is read from (the policy), else ``fallback_limit_mm`` (a control's box)."""
    rollouts, runs, windows = [], [], []
    for index, operator in enumerate(shapes.values()):
        rollout = roll_out(make_stepper(index), operator, path, strength)
        rollouts.append(rollout)
        runs.append(run_figures(rollout, limit_per_step(limit_source, rollout, fallback_limit_mm)))
        windows.append(cut_windows(rollout.executed_mm, WINDOW, WINDOW))
    return ShapeRuns(rollouts, runs, np.concatenate(windows))


def policy_runs(policy: Actor, shapes: dict[str, np.ndarray], path: str, strength: float = 1.0,
                rest: RestFadeConfig | None = None) -> ShapeRuns:
    return run_shapes(lambda _: OnlineStyleTransfer(policy, rest=rest), shapes, path, strength, policy)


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
    """Diagnostics of one policy: content fidelity, the thesis' style loss, speed distance, timing."""

    style: str
    content_mean_mm: float
    content_max_mm: float
    endpoint_mm: float
    style_loss: float
    velocity_distance_mm: float
    recognised: float  # the kinematic classifier's share labelled as this style (a diagnostic; NaN when not fitted)
    step_p50_ms: float
    step_p99_ms: float
    per_shape: dict[str, dict[str, float]] = field(default_factory=dict)


def figures_of(style: str, runs: ShapeRuns, shape_names: list[str], demonstrations: np.ndarray,
               loss_network: Autoencoder) -> StyleFigures:
    per_shape = {name: {"content_mean_mm": float(run.distance_mm.mean()), "content_max_mm": float(run.distance_mm.max()),
                        "endpoint_mm": float(run.end_distance_mm.mean()) if len(run.end_distance_mm) else 0.0}
                 for name, run in zip(shape_names, runs.runs)}
    distance = np.concatenate([r.distance_mm for r in runs.runs])
    ends = np.concatenate([r.end_distance_mm for r in runs.runs])
    seconds = runs.step_seconds
    return StyleFigures(style, float(distance.mean()), float(distance.max()), float(ends.mean()) if len(ends) else 0.0,
                        mean_style_loss(loss_network, runs.windows, demonstrations),
                        velocity_profile_distance(runs.windows, demonstrations), float("nan"),
                        1e3 * float(np.percentile(seconds, 50)), 1e3 * float(np.percentile(seconds, 99)), per_shape)


def style_fidelity(policy: Actor, demonstrations: np.ndarray, loss_network: Autoencoder,
                   shapes: dict[str, np.ndarray] | None = None, path: str = "ideal") -> tuple[StyleFigures, np.ndarray]:
    """Content fidelity, style loss, velocity distance and timing of one policy, and its judged windows."""
    shapes = shapes or evaluation_shapes()
    runs = policy_runs(policy, shapes, path)
    figures = figures_of(str(policy.info.get("style", "?")), runs, list(shapes), demonstrations, loss_network)
    return figures, runs.windows


def fit_classifier(style_data: dict[str, StyleData], seed: int = 0) -> tuple[ClassifierEnsemble, float]:
    """The cross-fitted kinematic classifier of the demonstrations (a diagnostic), and its held-out accuracy."""
    classifier = cross_fitted_classifier({s: d.windows for s, d in style_data.items()},
                                         seeds=tuple(range(seed, seed + CLASSIFIER_SEEDS)))
    return classifier, classifier.held_out_accuracy


@dataclass
class StrengthResult:
    strength: float
    path: str
    judges: dict[str, np.ndarray]
    motion: dict[str, MotionFigures]


@dataclass
class StyleEvaluation:
    styles: tuple[str, ...]  # the policies'
    judge_styles: tuple[str, ...]  # the judges' (their matrices' rows, and columns with none last; rows of unjudged ones empty)
    settings: EvaluationSettings
    shape_names: list[str]
    held_out: dict[str, np.ndarray]  # per judge, on take windows it was not built from
    judges: dict[str, np.ndarray]  # per judge, the policies' confusion
    controls: dict[str, dict[str, np.ndarray]]  # per control, per judge
    motion: dict[str, MotionFigures]
    strengths: list[StrengthResult]
    figures: dict[str, StyleFigures]
    baseline: dict[str, dict[str, float]]  # the operator's own motion against each style
    confusion: np.ndarray | None  # the classifier's (diagnostic)
    baseline_confusion: np.ndarray | None
    classifier_held_out_accuracy: float
    runs: dict[str, ShapeRuns] = field(default_factory=dict)  # per style, the policies' runs (strength 1)
    intent_use: dict[str, IntentUse] = field(default_factory=dict)  # the styles whose actor reads an intent
    judge_parameters: JudgeParameters = JUDGE_PARAMETERS  # what the judges were fitted with
    operator_use: dict[str, OperatorUse] = field(default_factory=dict)  # whether each style's offset follows the operator

    def to_dict(self) -> dict:
        listed = lambda matrices: {k: v.tolist() for k, v in matrices.items()}  # noqa: E731
        return {
            "styles": list(self.styles), "judge_styles": list(self.judge_styles),
            "judge_columns": [*self.judge_styles, "none"], "settings": asdict(self.settings),
            "shapes": self.shape_names,
            "judges": {"held_out": listed(self.held_out), "policies": listed(self.judges),
                       "controls": {c: listed(m) for c, m in self.controls.items()}},
            "motion": {s: m.to_dict() for s, m in self.motion.items()},
            "strengths": [{"strength": r.strength, "path": r.path, "judges": listed(r.judges),
                           "motion": {s: m.to_dict() for s, m in r.motion.items()}} for r in self.strengths],
            "figures": {k: asdict(v) for k, v in self.figures.items()}, "baseline": self.baseline,
            "confusion": None if self.confusion is None else self.confusion.tolist(),
            "baseline_confusion": None if self.baseline_confusion is None else self.baseline_confusion.tolist(),
            "classifier_held_out_accuracy": self.classifier_held_out_accuracy}


def control_confusions(policies: dict[str, Actor], judges: FittedJudges, shapes: dict[str, np.ndarray],
                       path: str) -> dict[str, dict[str, np.ndarray]]:
    """Each control offered as every style, in that style's policy's box (runs shared between equal boxes)."""
    out = {}
    for control in CONTROL_NAMES:
        cache: dict[float, np.ndarray] = {}
        windows = {}
        for style, policy in policies.items():
            box = offset_box_mm(policy)
            if box not in cache:
                def control_stepper(i: int, box: float = box, control: str = control) -> Stepper:
                    return make_control(control, box, seed=i)

                cache[box] = run_shapes(control_stepper, shapes, path).windows
            windows[style] = cache[box]
        out[control] = judges.confusions(windows)
    return out


def judge_runs(runs: dict[str, ShapeRuns], style_data: dict[str, StyleData],
               judges: FittedJudges) -> tuple[dict[str, np.ndarray], dict[str, MotionFigures]]:
    """The judges' confusions and each style's motion figures, of runs already made."""
    confusions = judges.confusions({style: r.windows for style, r in runs.items()})
    motion = {style: pool(r.runs, style_data[style].windows) for style, r in runs.items()}
    return confusions, motion


def judge_policies(policies: dict[str, Actor], style_data: dict[str, StyleData], judges: FittedJudges,
                   shapes: dict[str, np.ndarray], path: str, strength: float = 1.0,
                   rest: RestFadeConfig | None = None) -> tuple[dict[str, ShapeRuns], dict[str, np.ndarray],
                                                                dict[str, MotionFigures]]:
    runs = {style: policy_runs(policy, shapes, path, strength, rest) for style, policy in policies.items()}
    return (runs, *judge_runs(runs, style_data, judges))


def evaluate_styles(policies: dict[str, Actor], style_data: dict[str, StyleData], loss_network: Autoencoder,
                    settings: EvaluationSettings = EvaluationSettings(),
                    judges: FittedJudges | None = None) -> StyleEvaluation:
    styles = tuple(policies)
    missing = [s for s in styles if s not in style_data]
    if missing:
        raise ValueError(f"no demonstration for style(s) {', '.join(missing)}")
    judges = judges or fit_judges({s: d.windows for s, d in style_data.items()})
    shapes = settings.shapes()
    runs, confusions, motion = judge_policies(policies, style_data, judges, shapes, settings.path, rest=settings.rest)
    controls = control_confusions(policies, judges, shapes, settings.path)
    strengths = []
    for strength in settings.strengths:
        if strength != 1.0:
            _, c, m = judge_policies(policies, style_data, judges, shapes, settings.sweep_path, strength, settings.rest)
            strengths.append(StrengthResult(strength, settings.sweep_path, c, m))
    figures = {s: figures_of(s, runs[s], list(shapes), style_data[s].windows, loss_network) for s in styles}
    operator_windows = np.concatenate([cut_windows(op, WINDOW, WINDOW) for op in shapes.values()])
    baseline = {s: {"style_loss": mean_style_loss(loss_network, operator_windows, style_data[s].windows),
                    "velocity_distance_mm": velocity_profile_distance(operator_windows, style_data[s].windows)}
                for s in styles}
    confusion = baseline_confusion = None
    held_out_accuracy = float("nan")
    if settings.classifier:
        classifier, held_out_accuracy = fit_classifier({s: style_data[s] for s in styles}, settings.seed)
        true, predicted = [], []
        for index, style in enumerate(styles):
            labels = classifier.predict(runs[style].windows)
            figures[style].recognised = float(np.mean(labels == index))
            true.append(np.full(len(labels), index))
            predicted.append(labels)
        confusion = confusion_matrix(np.concatenate(true), np.concatenate(predicted), len(styles))
        operator_labels = np.bincount(classifier.predict(operator_windows), minlength=len(styles))
        baseline_confusion = np.tile(operator_labels, (len(styles), 1))
    intent = {s: intent_use(policies[s], runs[s].rollouts, WINDOW, settings.rest) for s in styles}
    operator = {s: operator_use(runs[s].rollouts, WINDOW) for s in styles}
    return StyleEvaluation(styles, judges.styles, settings, list(shapes), judges.held_out, confusions, controls, motion,
                           strengths, figures, baseline, confusion, baseline_confusion, held_out_accuracy, runs,
                           {s: use for s, use in intent.items() if use is not None}, judges.parameters,
                           {s: use for s, use in operator.items() if use is not None})
