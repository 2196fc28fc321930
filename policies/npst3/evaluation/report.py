"""The text ``npst eval styles`` prints: judges beside controls, motion targets, strengths, diagnostics."""

from __future__ import annotations

import numpy as np

from policies.npst3.evaluation.classifier import format_confusion
from policies.npst3.evaluation.evaluate import StyleEvaluation
from policies.npst3.evaluation.judges import diagonal, forced_choice_possible, none_share
from policies.npst3.evaluation.motion_targets import MOTION_TARGETS, MotionFigures, MotionTargets

JUDGE_TARGET = 0.80  # every judge, on the diagonal
CONTROL_MARGIN = 0.30  # every judge's diagonal on the policies above its diagonal on every control, per style


def pooled(matrix: np.ndarray) -> float:
    return float(np.trace(matrix) / max(matrix.sum(), 1e-12))


def _row(label: str, values: np.ndarray, overall: float, width: int) -> str:
    cells = "".join("    n/a" if np.isnan(v) else f"{100 * v:6.0f}%" for v in values)
    return f"{label:{width}}{cells}{100 * overall:7.0f}%"


FORCED_CHOICE_NOT_JUDGED = "not judged: it gives each style once, so it needs policies of two styles or more"


def forced_choice_judged(evaluation: StyleEvaluation) -> bool:
    """Whether the forced choice ran on the policies (it leaves an empty matrix where it could not)."""
    return forced_choice_possible(len(evaluation.styles))


def format_judges(evaluation: StyleEvaluation) -> str:
    styles = evaluation.judge_styles
    judged = [styles.index(s) for s in evaluation.styles]  # the margins count the styles with a policy
    width = 38
    lines = [f"Judges (frozen in policies/npst3/evaluation/parameters.py; windows of the executed motion, "
             f"path {evaluation.settings.path}): share recognised as intended",
             f"{'judge / motion':{width}}" + "".join(f"{s:>7}" for s in styles) + f"{'all':>8}"]
    verdicts = []
    for name, matrix in evaluation.judges.items():
        takes = diagonal(evaluation.held_out[name])
        lines.append(_row(f"{name}: takes, held out", takes, pooled(evaluation.held_out[name]), width))
        if name == "forced-choice" and not forced_choice_judged(evaluation):
            verdicts.append(f"{name}: {FORCED_CHOICE_NOT_JUDGED} (got {', '.join(evaluation.styles)})")
            continue
        policy = diagonal(matrix)
        lines.append(_row(f"{name}: policies", policy, pooled(matrix), width))
        if matrix[:, -1].any():
            lines.append(_row(f"{name}: policies, as no style", none_share(matrix),
                              float(matrix[:, -1].sum() / max(matrix.sum(), 1e-12)), width))
        best_control = np.zeros(len(styles))
        for control, by_judge in evaluation.controls.items():
            control_diagonal = diagonal(by_judge[name])
            best_control = np.fmax(best_control, control_diagonal)
            lines.append(_row(f"{name}: control {control}", control_diagonal, pooled(by_judge[name]), width))
        margin = policy - best_control
        for label, values in (("policy", margin), ("takes", takes - best_control)):
            # The takes' line: whether the volunteer's own held-out windows would clear the margin.
            lines.append(f"{f'{name}: {label} - best control':{width}}"
                         + "".join("    n/a" if np.isnan(m) else f"{100 * m:+6.0f} " for m in values))
        above = margin[judged] >= CONTROL_MARGIN
        verdicts.append(f"{name}: diagonal {100 * pooled(matrix):.0f}% "
                        f"({'pass' if pooled(matrix) >= JUDGE_TARGET else 'FAIL'} >= {100 * JUDGE_TARGET:.0f}%), "
                        f"{int(np.sum(above))} of {len(judged)} styles at least "
                        f"{100 * CONTROL_MARGIN:.0f} points above every control "
                        f"({'pass' if np.all(above) else 'FAIL'})")
    lines += verdicts
    quantile = evaluation.judge_parameters.reject_quantile
    if quantile is None:
        lines.append("(closed set: every window given its nearest style, never none)")
    else:
        lines.append(f"(dtw, laban and geometry may answer no style: a window farther from its nearest style than "
                     f"{100 * quantile:.0f} % of that style's held-out take windows counts as none, for policies, "
                     f"controls and takes alike; the forced choice gives each style once)")
    lines.append(f"judge parameters: {evaluation.judge_parameters}")
    return "\n".join(lines)


def _cell(value: str, ok: bool) -> str:
    return f"{value} {'ok' if ok else 'FAIL'}"


def format_motion(motion: dict[str, MotionFigures], title: str, targets: MotionTargets = MOTION_TARGETS) -> str:
    header = (f"{'style':8}{'continuity':>16}{'frozen':>11}{'pinned':>11}{'speed W1':>14}{'accel W1':>14}"
              f"{'content':>13}{'endpoint':>13}{'LDJ [take range]':>27}  all")
    lines = [title, f"targets: continuity <= {targets.continuity_ratio} (b: largest step into a window start / median step; m: for "
                    f"policies with no window starts, the mean step at the 5 s marks / the mean step), frozen <= {100 * targets.frozen_share:.0f}%, pinned <= "
                    f"{100 * targets.pinned_share:.0f}%, W1 <= {targets.distribution_ratio} x the operator's, content <= "
                    f"{targets.content_mean_mm:.0f} mm, endpoint <= {targets.endpoint_mm:.0f} mm, LDJ within the take's",
             header]
    for style, m in motion.items():
        c = m.checks(targets)
        low, high = m.ldj_take_range
        lines.append(f"{style:8}"
                     f"{_cell(f'{m.continuity_ratio:5.2f} {m.continuity_kind[0]}', c['continuity']):>16}"
                     f"{_cell(f'{100 * m.frozen_share:4.0f}%', c['frozen']):>11}"
                     f"{_cell(f'{100 * m.pinned_share:4.0f}%', c['pinned']):>11}"
                     f"{_cell(f'{m.speed_ratio:5.2f}', c['speed']):>14}"
                     f"{_cell(f'{m.acceleration_ratio:5.2f}', c['acceleration']):>14}"
                     f"{_cell(f'{m.content_mean_mm:5.1f}', c['content']):>13}"
                     f"{_cell(f'{m.endpoint_mm:5.1f}', c['endpoint']):>13}"
                     f"{_cell(f'{m.ldj_median:6.1f} [{low:.1f}, {high:.1f}]', c['smoothness']):>27}"
                     f"  {'meets' if m.meets(targets) else 'FAILS'}")
    lines.append("(W1 columns: the distance to the style take over the unstyled operator's; "
                 + ", ".join(f"{s} speed {m.speed_w1_mm:.1f}/{m.speed_w1_operator_mm:.1f} mm" for s, m in motion.items())
                 + ")")
    lines.append("(largest step of all over the median, a diagnostic that also counts a style's own speed changes: "
                 + ", ".join(f"{s} {m.largest_ratio:.2f}" for s, m in motion.items()) + ")")
    lines.append("(tonality, a diagnostic: share of a 5 s window's velocity power at its strongest frequency, median; "
                 "near 1 is a steady cycle; executed / its offset from the operator / the take: "
                 + ", ".join(f"{s} {m.tonality_median:.2f}/{m.tonality_offset:.2f}/{m.tonality_take:.2f}"
                             for s, m in motion.items())
                 + "; the unstyled operator on the same shapes: "
                 + ", ".join(sorted({f"{m.tonality_operator:.2f}" for m in motion.values()})) + ")")
    lines.append("(periodicity, a diagnostic: a 5 s window's velocity autocorrelation at its best lag past the first "
                 "negative one, up to 2.5 s, median; near 1 repeats itself whatever the cycle's shape; executed / offset / "
                 "the take: "
                 + ", ".join(f"{s} {m.periodicity_median:.2f}/{m.periodicity_offset:.2f}/{m.periodicity_take:.2f}"
                             for s, m in motion.items())
                 + "; the unstyled operator: "
                 + ", ".join(sorted({f"{m.periodicity_operator:.2f}" for m in motion.values()})) + ")")
    return "\n".join(lines)


def format_strengths(evaluation: StyleEvaluation) -> str:
    if not evaluation.strengths:
        return ""
    lines = [f"Strengths (path {evaluation.strengths[0].path}): judges' diagonals, and the motion targets each style misses"]
    for result in evaluation.strengths:
        judges = ", ".join(f"{name} {100 * pooled(m):.0f}%" for name, m in result.judges.items())
        misses = "; ".join(f"{s}: " + (", ".join(k for k, ok in m.checks().items() if not ok) or "none")
                           for s, m in result.motion.items())
        lines.append(f"strength {result.strength:.2f}: {judges} | misses {misses}")
    return "\n".join(lines)


def format_diagnostics(evaluation: StyleEvaluation) -> str:
    lines = [f"Diagnostics (path {evaluation.settings.path}; distances in mm, speeds in mm per 0.1 s)",
             f"{'style':8} {'content mean':>13} {'max':>8} {'endpoint':>9} {'style loss':>11} {'(operator)':>11} "
             f"{'vel. dist':>10} {'(operator)':>11} {'classifier':>11} {'step p99':>9}"]
    for style, f in evaluation.figures.items():
        b = evaluation.baseline[style]
        recognised = "n/a" if np.isnan(f.recognised) else f"{100 * f.recognised:.0f}%"
        lines.append(f"{style:8} {f.content_mean_mm:13.1f} {f.content_max_mm:8.1f} {f.endpoint_mm:9.1f} "
                     f"{f.style_loss:11.4f} {b['style_loss']:11.4f} {f.velocity_distance_mm:10.2f} "
                     f"{b['velocity_distance_mm']:11.2f} {recognised:>11} {f.step_p99_ms:7.2f}ms")
    if evaluation.intent_use:
        lines.append("intent use (sd of the targets' difference between intent seeds 0 and 1 / sd of the offset from "
                     "the operator; 0: the intent is ignored): "
                     + ", ".join(f"{s} {u.difference_sd_mm:.1f}/{u.offset_sd_mm:.1f} mm"
                                 for s, u in evaluation.intent_use.items()))
    if evaluation.operator_use:
        lines.append("operator use (the offsets' correlation between shapes under one intent, mean over pairs (lowest); "
                     "near 1: the same offset whatever the operator does): "
                     + ", ".join(f"{s} {u.correlation:.2f} ({u.lowest:.2f})" for s, u in evaluation.operator_use.items()))
    if evaluation.confusion is not None:
        assert evaluation.baseline_confusion is not None  # the evaluation computes both or neither
        lines.append(f"kinematic classifier (a diagnostic: it reads the statistics the cpu reward reads), held out "
                     f"on the takes: {100 * evaluation.classifier_held_out_accuracy:.0f}%")
        lines.append(format_confusion(evaluation.confusion, evaluation.styles, "Kinematic classifier on the policies"))
        lines.append(format_confusion(evaluation.baseline_confusion, evaluation.styles,
                                      "Kinematic classifier on the operator's unstyled motion, for every intended style"))
    return "\n".join(lines)


def format_evaluation(evaluation: StyleEvaluation) -> str:
    shapes = "validation" if evaluation.settings.validation else "evaluation"
    forced = evaluation.judges.get("forced-choice")
    parts = [f"NPST3 style evaluation on the {shapes} shapes ({', '.join(evaluation.shape_names)}; "
             f"{evaluation.settings.steps} samples at 10 Hz each)",
             format_judges(evaluation)]
    if forced is not None and forced_choice_judged(evaluation):
        parts.append(format_confusion(np.round(forced).astype(np.int64), evaluation.judge_styles,
                                      "Forced choice, each style given once (cf. thesis Figure 28: 55% by 73 volunteers)"))
    parts += [format_motion(evaluation.motion, f"Motion targets (executed end effector, path "
                                               f"{evaluation.settings.path}, strength 1)"),
              format_strengths(evaluation), format_diagnostics(evaluation)]
    return "\n\n".join(p for p in parts if p)
