"""Choose one policy among candidates of a style (seeds, training snapshots) on the validation shapes.

TD3 policies of the same settings differ a lot from seed to seed and from one snapshot of a run to
the next. Choosing on :func:`~policies.npst3.evaluation.shapes.validation_shapes` (other planes, other random
walks) keeps the evaluation shapes for reporting. A candidate qualifies when it meets the content
targets there; among those, the best recognised wins (the mean of the DTW and Laban judges' diagonals
for the style: the forced choice needs one candidate of every style at once), then the one meeting
more motion targets, then the smaller velocity distance. The runs go through the daemon's smoother
(``path``), which is cheaper than the full path and close to it.

Snapshots of one run are ranked by their recognised fraction averaged with the run's snapshots just
before and after (``neighbours``): the best of many noisy scores is usually a lucky one, and a
policy whose neighbours in training also score well is the likelier to hold up on other shapes.
Candidates are in the same run when they share a folder; their names sort in training order.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.evaluation.evaluate import figures_of, policy_runs
from policies.npst3.evaluation.judges import FittedJudges, diagonal, judge_confusion
from policies.npst3.evaluation.motion_targets import pool
from policies.npst3.evaluation.shapes import EVAL_STEPS, validation_shapes
from policies.npst3.networks import Actor
from policies.npst3.style_data import StyleData


@dataclass(frozen=True)
class SelectionLimits:
    content_mean_mm: float = 50.0
    endpoint_mm: float = 30.0


@dataclass
class CandidateScore:
    name: str
    content_mean_mm: float
    endpoint_mm: float
    velocity_distance_mm: float
    recognised: float  # the judges' mean diagonal for the style
    qualifies: bool
    targets_met: int = 0  # motion targets met on the validation shapes
    smoothed: float = float("nan")  # recognised, averaged with the same run's neighbouring snapshots

    def rank_key(self) -> tuple:
        return (self.qualifies, self.smoothed, self.targets_met, self.recognised, -self.velocity_distance_mm)


def smooth_over_runs(scores: list[CandidateScore], neighbours: int = 1) -> list[CandidateScore]:
    """Each score with ``smoothed`` = mean recognised over it and up to ``neighbours`` snapshots either side
    in its run (the candidates sharing its folder, in name order)."""
    runs: dict[Path, list[CandidateScore]] = {}
    for score in scores:
        runs.setdefault(Path(score.name).parent, []).append(score)
    smoothed = {}
    for run in runs.values():
        run.sort(key=lambda s: s.name)
        for i, score in enumerate(run):
            near = run[max(i - neighbours, 0):i + neighbours + 1]
            smoothed[score.name] = float(np.mean([s.recognised for s in near]))
    return [replace(s, smoothed=smoothed[s.name]) for s in scores]


SELECTION_JUDGES = ("dtw", "laban")  # the judges that score one candidate alone


def score_candidates(candidates: dict[str, Actor], style: str, style_data: dict[str, StyleData],
                     judges: FittedJudges, loss_network: Autoencoder,
                     limits: SelectionLimits = SelectionLimits(), steps: int = EVAL_STEPS,
                     neighbours: int = 1, path: str = "smoother") -> list[CandidateScore]:
    """Every candidate's validation figures, best first (see :func:`smooth_over_runs` for ``neighbours``)."""
    if style not in judges.styles:
        raise ValueError(f"style {style!r} is not one the judges know ({', '.join(judges.styles)})")
    index = judges.styles.index(style)
    shapes = validation_shapes(steps)
    scores = []
    for name, policy in candidates.items():
        runs = policy_runs(policy, shapes, path)
        figures = figures_of(style, runs, list(shapes), style_data[style].windows, loss_network)
        recognised = float(np.mean([diagonal(judge_confusion(judges.judges[j], {style: runs.windows},
                                                             judges.parameters))[index]
                                    for j in SELECTION_JUDGES]))
        met = sum(pool(runs.runs, style_data[style].windows).checks().values())
        qualifies = figures.content_mean_mm <= limits.content_mean_mm and figures.endpoint_mm <= limits.endpoint_mm
        scores.append(CandidateScore(name, figures.content_mean_mm, figures.endpoint_mm,
                                     figures.velocity_distance_mm, recognised, qualifies, met))
    return sorted(smooth_over_runs(scores, neighbours), key=CandidateScore.rank_key, reverse=True)


def format_scores(scores: list[CandidateScore], style: str) -> str:
    width = max(9, *(len(s.name) for s in scores))
    lines = [f"{style}: candidates on the validation shapes, best first (recognised: the DTW and Laban judges' mean)",
             f"{'candidate':{width}} {'content mean':>13} {'endpoint':>9} {'vel. dist':>10} {'recognised':>11} "
             f"{'with neighbours':>16} {'targets met':>12}  within limits"]
    for s in scores:
        lines.append(f"{s.name:{width}} {s.content_mean_mm:13.1f} {s.endpoint_mm:9.1f} {s.velocity_distance_mm:10.2f} "
                     f"{100 * s.recognised:10.0f}% {100 * s.smoothed:15.0f}% {s.targets_met:12d}  "
                     f"{'yes' if s.qualifies else 'no'}")
    return "\n".join(lines)
