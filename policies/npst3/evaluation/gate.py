"""Whether a candidate set of style policies replaces the shipped set (``npst eval gate``).

Both sets are judged in one run, on the evaluation shapes (the held-out families: never the validation shapes
that candidates are chosen on), by the same fitted judges. The candidate set is the shipped set with the
styles the candidate brings replaced, so a new policy of one style is judged beside the others it would ship
with: the forced choice gives each style once, and a new sad that looks like calm costs calm as well.

The candidate set replaces the shipped one only if, against the shipped set:

- the mean over the judges of their diagonals (each judge's mean over the styles) is higher;
- the geometry judge's is no lower: no training reward reads geometry, so it is the judge a policy cannot have
  learnt from its reward, and a gain elsewhere paid for with it is not taken;
- no fewer motion checks are met, summed over the styles.

Ties go to the shipped set: a candidate has to be better, not as good.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from policies.npst3.evaluation.evaluate import ShapeRuns, judge_runs, policy_runs
from policies.npst3.evaluation.judges import FittedJudges, diagonal
from policies.npst3.networks import Actor
from policies.npst3.style_data import StyleData

UNREAD_JUDGE = "geometry"  # the judge no reward term reads: never traded away


@dataclass(frozen=True)
class SetScore:
    """What the gate compares: per judge, each style's diagonal (share recognised as intended), and the checks."""

    diagonals: dict[str, dict[str, float]]  # judge -> style -> share in [0, 1]
    checks: dict[str, dict[str, bool]]  # style -> motion check -> met

    def judge_mean(self, judge: str) -> float:
        return float(np.mean(list(self.diagonals[judge].values())))

    @property
    def mean(self) -> float:
        """The mean over the judges of each judge's mean over the styles."""
        return float(np.mean([self.judge_mean(judge) for judge in self.diagonals]))

    @property
    def checks_met(self) -> int:
        return sum(sum(by_check.values()) for by_check in self.checks.values())

    @property
    def checks_total(self) -> int:
        return sum(len(by_check) for by_check in self.checks.values())


def score_runs(runs: dict[str, ShapeRuns], style_data: dict[str, StyleData], judges: FittedJudges) -> SetScore:
    """The gate's figures of one set's runs (every style: the forced choice judges them together)."""
    confusions, motion = judge_runs(runs, style_data, judges)
    index = [judges.styles.index(style) for style in runs]
    diagonals = {}
    for judge, matrix in confusions.items():
        shares = diagonal(matrix)
        diagonals[judge] = {style: float(shares[i]) for style, i in zip(runs, index)}
    return SetScore(diagonals, {style: figures.checks() for style, figures in motion.items()})


def judge_sets(shipped: dict[str, Actor], replacements: dict[str, Actor], style_data: dict[str, StyleData],
               judges: FittedJudges, shapes: dict[str, np.ndarray], path: str) -> tuple[SetScore, SetScore]:
    """The shipped set's score and the candidate's (the shipped set with ``replacements``); the styles not
    replaced are run once for both (a run is deterministic)."""
    runs = {style: policy_runs(policy, shapes, path) for style, policy in shipped.items()}
    candidate = runs | {style: policy_runs(policy, shapes, path) for style, policy in replacements.items()}
    return score_runs(runs, style_data, judges), score_runs(candidate, style_data, judges)


@dataclass(frozen=True)
class GateVerdict:
    replaces: bool
    reasons: list[str]  # one line per condition, met or not


def gate(shipped: SetScore, candidate: SetScore) -> GateVerdict:
    """The rule of this module's docstring, each condition with its figures."""
    if set(shipped.diagonals) != set(candidate.diagonals) or set(shipped.checks) != set(candidate.checks):
        raise ValueError("the two sets were not judged alike (different judges or styles)")
    if UNREAD_JUDGE not in shipped.diagonals:
        raise ValueError(f"the {UNREAD_JUDGE} judge did not judge the sets")
    higher = candidate.mean > shipped.mean
    unread_kept = candidate.judge_mean(UNREAD_JUDGE) >= shipped.judge_mean(UNREAD_JUDGE)
    checks_kept = candidate.checks_met >= shipped.checks_met
    reasons = [
        f"{'met' if higher else 'NOT met'}: judges' mean {100 * candidate.mean:.2f} % against "
        f"{100 * shipped.mean:.2f} % (must be higher)",
        f"{'met' if unread_kept else 'NOT met'}: {UNREAD_JUDGE} {100 * candidate.judge_mean(UNREAD_JUDGE):.2f} % "
        f"against {100 * shipped.judge_mean(UNREAD_JUDGE):.2f} % (must be no lower)",
        f"{'met' if checks_kept else 'NOT met'}: motion checks {candidate.checks_met} of {candidate.checks_total} "
        f"against {shipped.checks_met} of {shipped.checks_total} (must be no fewer)",
    ]
    return GateVerdict(higher and unread_kept and checks_kept, reasons)


def format_gate(shipped: SetScore, candidate: SetScore, verdict: GateVerdict, replaced: list[str]) -> str:
    styles = list(shipped.checks)
    lines = [f"{'judge':16}{'set':11}" + "".join(f"{s:>8}" for s in styles) + f"{'mean':>9}"]
    for judge in shipped.diagonals:
        for label, score in (("shipped", shipped), ("candidate", candidate)):
            cells = "".join(f"{100 * score.diagonals[judge][s]:7.0f}%" for s in styles)
            lines.append(f"{judge:16}{label:11}{cells}{100 * score.judge_mean(judge):8.2f}%")
    for label, score in (("shipped", shipped), ("candidate", candidate)):
        cells = "".join(f"{sum(score.checks[s].values()):>5}/{len(score.checks[s])}" for s in styles)
        lines.append(f"{'motion checks':16}{label:11}{cells}{score.checks_met:>6}/{score.checks_total}")
    lines += verdict.reasons
    outcome = "REPLACES the shipped set" if verdict.replaces else "does not replace the shipped set"
    lines.append(f"verdict: the candidate ({', '.join(replaced)} replaced) {outcome}")
    return "\n".join(lines)
