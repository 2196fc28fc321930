"""The judges of ``npst eval styles``, fitted on the takes, and what they make of motion windows.

Four judges, none of them a training reward: DTW matching of speed profiles (:mod:`.dtw_judge`,
on the raw motion), Laban Effort by nearest centroid (:mod:`.laban_judge`), the thesis' forced
choice over velocity spectra (:mod:`.forced_choice`), and the path's shape (:mod:`.geometry_judge`).
The first three read speeds, accelerations and jerks, which the ``v`` and ``kinematic`` reward terms
match to the takes; the geometry judge reads turning and thickness, which no term matches (turning is
bounded by the accelerations, see its module). Each is cross-fitted over blocks of the takes in time
(:mod:`.folds`): its held-out accuracy counts only take windows it was not built from. New motion is
judged by the judge built from all the take windows.

A judge's confusion matrix has the intended style in rows and the one recognised in columns, with
one column more, last: the windows recognised as no style. DTW, Laban and geometry label every window
on its own, with the nearest style, or none where the window is farther from it than most of that
style's own held-out take windows are (:class:`OpenSetJudge`); forced choice labels the windows of a
group together, one per intended style, each style given once (its last column stays empty).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from policies.npst3.evaluation.dtw_judge import build_dtw_judge
from policies.npst3.evaluation.folds import time_folds
from policies.npst3.evaluation.forced_choice import build_spectrum_judge, forced_choice_confusion
from policies.npst3.evaluation.geometry_judge import build_geometry_judge
from policies.npst3.evaluation.laban_judge import build_laban_judge
from policies.npst3.evaluation.parameters import JUDGE_PARAMETERS, JudgeParameters

JUDGE_NAMES = ("dtw", "laban", "forced-choice", "geometry")


def forced_choice_possible(styles_offered: int) -> bool:
    """The forced choice gives each offered style once: one output alone cannot be told from anything."""
    return styles_offered >= 2


class Judge(Protocol):
    @property
    def name(self) -> str: ...

    @property
    def styles(self) -> tuple[str, ...]: ...

    def costs(self, windows: np.ndarray) -> np.ndarray:
        """(N, len(styles)), lower: more like that style."""


def build_judge(name: str, windows_by_style: dict[str, np.ndarray], parameters: JudgeParameters) -> Judge:
    if name == "dtw":
        return build_dtw_judge(windows_by_style, parameters.dtw)
    if name == "laban":
        return build_laban_judge(windows_by_style, parameters.laban)
    if name == "forced-choice":
        return build_spectrum_judge(windows_by_style, parameters.forced_choice, parameters.rate_hz)
    if name == "geometry":
        return build_geometry_judge(windows_by_style, parameters.geometry)
    raise ValueError(f"unknown judge {name!r} (use one of {', '.join(JUDGE_NAMES)})")


@dataclass(frozen=True)
class OpenSetJudge:
    """A nearest-style judge that may answer none: a window whose cost to its nearest style is above that
    style's threshold is recognised as no style. The thresholds come from the takes alone (the
    ``reject_quantile`` of each style's held-out take windows' costs to their own style)."""

    inner: Judge
    thresholds: np.ndarray  # (styles,), in the inner judge's cost units

    @property
    def name(self) -> str:
        return self.inner.name

    @property
    def styles(self) -> tuple[str, ...]:
        return self.inner.styles

    def costs(self, windows: np.ndarray) -> np.ndarray:
        return self.inner.costs(windows)


def recognised(judge: Judge, costs: np.ndarray) -> np.ndarray:
    """Each window's label from its (N, styles) costs: the nearest style's index, or ``len(styles)``
    (none) where an open-set judge turns the window away."""
    nearest = costs.argmin(axis=1)
    if not isinstance(judge, OpenSetJudge):
        return nearest
    rejected = costs[np.arange(len(costs)), nearest] > judge.thresholds[nearest]
    return np.where(rejected, len(judge.styles), nearest)


def judge_confusion(judge: Judge, windows_by_intended: dict[str, np.ndarray],
                    parameters: JudgeParameters = JUDGE_PARAMETERS) -> np.ndarray:
    """(n, n + 1) counts over the judge's styles and none, rows of styles not offered left empty (forced
    choice: expected counts over equally good assignments, among the offered styles only, and nothing
    where fewer than two are offered: one output alone cannot be told from anything)."""
    unknown = [s for s in windows_by_intended if s not in judge.styles]
    if unknown:
        raise ValueError(f"windows for {', '.join(unknown)}, a style the judge does not know ({', '.join(judge.styles)})")
    n = len(judge.styles)
    offered = [judge.styles.index(s) for s in windows_by_intended]
    matrix = np.zeros((n, n + 1))
    if judge.name == "forced-choice":
        counts = {len(w) for w in windows_by_intended.values()}
        if len(counts) > 1:
            raise ValueError(f"forced choice needs as many windows for every style, got {sorted(counts)}")
        if not forced_choice_possible(len(offered)) or counts == {0}:
            return matrix
        costs = np.stack([judge.costs(w)[:, offered] for w in windows_by_intended.values()], axis=1)
        matrix[np.ix_(offered, offered)] = forced_choice_confusion(costs, parameters.forced_choice.tie_tolerance)
        return matrix
    for i, windows in zip(offered, windows_by_intended.values()):
        if len(windows):
            matrix[i] = np.bincount(recognised(judge, judge.costs(windows)), minlength=n + 1)
    return matrix


def _row_share(counts: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    totals = matrix.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(totals > 0, counts / totals, np.nan)


def diagonal(matrix: np.ndarray) -> np.ndarray:
    """Per intended style, the share recognised as intended (NaN for a style without windows)."""
    return _row_share(np.diag(matrix), matrix)


def none_share(matrix: np.ndarray) -> np.ndarray:
    """Per intended style, the share recognised as no style (NaN for a style without windows)."""
    return _row_share(matrix[:, -1], matrix)


@dataclass(frozen=True)
class FittedJudges:
    styles: tuple[str, ...]
    judges: dict[str, Judge]  # built from every take window
    held_out: dict[str, np.ndarray]  # per judge, its confusion on take windows it was not built from
    parameters: JudgeParameters

    def confusions(self, windows_by_intended: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {name: judge_confusion(judge, windows_by_intended, self.parameters) for name, judge in self.judges.items()}


def _folds(windows_by_style: dict[str, np.ndarray], parameters: JudgeParameters
           ) -> Iterator[tuple[dict[str, np.ndarray], dict[str, np.ndarray]]]:
    """Per fold, (the windows a judge is built from, the held-out block), per style (``gap`` windows
    either side of the block in neither)."""
    splits = {s: time_folds(len(w), parameters.folds, parameters.gap) for s, w in windows_by_style.items()}
    for fold in range(parameters.folds):
        yield ({s: w[splits[s][fold][0]] for s, w in windows_by_style.items()},
               {s: w[splits[s][fold][1]] for s, w in windows_by_style.items()})


def cross_fitted_costs(name: str, windows_by_style: dict[str, np.ndarray],
                       parameters: JudgeParameters) -> dict[str, np.ndarray]:
    """Per style, the (N_s, styles) costs of its take windows, each block judged by the judge built
    from the rest."""
    parts: dict[str, list[np.ndarray]] = {s: [] for s in windows_by_style}
    for train, test in _folds(windows_by_style, parameters):
        judge = build_judge(name, train, parameters)
        for s, held_out in test.items():
            parts[s].append(judge.costs(held_out))
    return {s: np.concatenate(p) for s, p in parts.items()}


def rejection_thresholds(held_out_costs: dict[str, np.ndarray], quantile: float) -> np.ndarray:
    """Per style, the ``quantile`` of its held-out take windows' costs to their own style."""
    return np.array([np.quantile(costs[:, k], quantile) for k, costs in enumerate(held_out_costs.values())])


def forced_choice_held_out(windows_by_style: dict[str, np.ndarray], parameters: JudgeParameters) -> np.ndarray:
    """The forced choice's confusion on the takes, cross-fitted: the k-th held-out window of every
    style's block make one group, as many groups as the shortest block has windows."""
    n = len(windows_by_style)
    matrix = np.zeros((n, n + 1))
    for train, test in _folds(windows_by_style, parameters):
        shortest = min(len(t) for t in test.values())
        matrix += judge_confusion(build_judge("forced-choice", train, parameters),
                                  {s: t[:shortest] for s, t in test.items()}, parameters)
    return matrix


def fit_judge(name: str, windows_by_style: dict[str, np.ndarray], parameters: JudgeParameters) -> tuple[Judge, np.ndarray]:
    """One judge built from every take window, and its held-out confusion on the takes. A nearest-style
    judge is open-set where ``parameters.reject_quantile`` is set, its thresholds from the held-out costs
    (so on the takes it turns away about 1 - quantile of each style's windows, by construction)."""
    if name == "forced-choice":
        return build_judge(name, windows_by_style, parameters), forced_choice_held_out(windows_by_style, parameters)
    held_out_costs = cross_fitted_costs(name, windows_by_style, parameters)
    judge: Judge = build_judge(name, windows_by_style, parameters)
    if parameters.reject_quantile is not None:
        # The thresholds come from judges built from three blocks of four; the judge built from all the
        # windows sits a little nearer to new motion, so it turns away slightly fewer than the takes'.
        judge = OpenSetJudge(judge, rejection_thresholds(held_out_costs, parameters.reject_quantile))
    n = len(windows_by_style)
    matrix = np.zeros((n, n + 1))
    for i, costs in enumerate(held_out_costs.values()):
        matrix[i] = np.bincount(recognised(judge, costs), minlength=n + 1)
    return judge, matrix


def fit_judges(windows_by_style: dict[str, np.ndarray], parameters: JudgeParameters = JUDGE_PARAMETERS) -> FittedJudges:
    """Every judge, built from all the take windows, with its cross-fitted held-out confusion."""
    if len(windows_by_style) < 2:
        raise ValueError("judging a style needs at least two styles to tell apart")
    fitted = {name: fit_judge(name, windows_by_style, parameters) for name in JUDGE_NAMES}
    return FittedJudges(tuple(windows_by_style), {name: judge for name, (judge, _) in fitted.items()},
                        {name: held_out for name, (_, held_out) in fitted.items()}, parameters)
