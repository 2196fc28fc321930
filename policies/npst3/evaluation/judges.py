"""The judges of ``npst eval styles``, fitted on the takes, and what they make of motion windows.

Four judges, none of them a training reward: DTW matching of speed profiles (:mod:`.dtw_judge`,
on the raw motion), Laban Effort by nearest centroid (:mod:`.laban_judge`), the thesis' forced
choice over velocity spectra (:mod:`.forced_choice`), and the path's shape (:mod:`.geometry_judge`).
The first three read speeds, accelerations and jerks, which the ``v`` and ``kinematic`` reward terms
match to the takes; the geometry judge reads turning and thickness, which no term matches (turning is
bounded by the accelerations, see its module). Each is cross-fitted over blocks of the takes in time
(:mod:`.folds`): its held-out accuracy counts only take windows it was not built from. New motion is
judged by the judge built from all the take windows.

A judge's confusion matrix has the intended style in rows and the one recognised in columns.
DTW and Laban label every window on its own (the nearest style); forced choice labels the windows
of a group together, one per intended style, each style given once.
"""

from __future__ import annotations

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
    name: str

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


def judge_confusion(judge: Judge, windows_by_intended: dict[str, np.ndarray],
                    parameters: JudgeParameters = JUDGE_PARAMETERS) -> np.ndarray:
    """(n, n) counts over the judge's styles, rows of styles not offered left empty (forced choice:
    expected counts over equally good assignments, among the offered styles only, and nothing where
    fewer than two are offered: one output alone cannot be told from anything)."""
    unknown = [s for s in windows_by_intended if s not in judge.styles]
    if unknown:
        raise ValueError(f"windows for {', '.join(unknown)}, a style the judge does not know ({', '.join(judge.styles)})")
    n = len(judge.styles)
    offered = [judge.styles.index(s) for s in windows_by_intended]
    matrix = np.zeros((n, n))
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
            matrix[i] = np.bincount(judge.costs(windows).argmin(axis=1), minlength=n)
    return matrix


def diagonal(matrix: np.ndarray) -> np.ndarray:
    """Per intended style, the share recognised as intended (NaN for a style without windows)."""
    totals = matrix.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(totals > 0, np.diag(matrix) / totals, np.nan)


@dataclass(frozen=True)
class FittedJudges:
    styles: tuple[str, ...]
    judges: dict[str, Judge]  # built from every take window
    held_out: dict[str, np.ndarray]  # per judge, its confusion on take windows it was not built from
    parameters: JudgeParameters

    def confusions(self, windows_by_intended: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {name: judge_confusion(judge, windows_by_intended, self.parameters) for name, judge in self.judges.items()}


def held_out_confusion(name: str, windows_by_style: dict[str, np.ndarray], parameters: JudgeParameters) -> np.ndarray:
    """A judge's confusion on the takes, each block of each take judged by the judge built from the
    rest (less ``gap`` windows either side). Forced choice groups the k-th held-out window of every
    style's block, as many groups as the shortest block has windows."""
    splits = {s: time_folds(len(w), parameters.folds, parameters.gap) for s, w in windows_by_style.items()}
    n = len(windows_by_style)
    matrix = np.zeros((n, n))
    for fold in range(parameters.folds):
        train = {s: w[splits[s][fold][0]] for s, w in windows_by_style.items()}
        test = {s: w[splits[s][fold][1]] for s, w in windows_by_style.items()}
        if name == "forced-choice":
            shortest = min(len(t) for t in test.values())
            test = {s: t[:shortest] for s, t in test.items()}
        matrix += judge_confusion(build_judge(name, train, parameters), test, parameters)
    return matrix


def fit_judges(windows_by_style: dict[str, np.ndarray], parameters: JudgeParameters = JUDGE_PARAMETERS) -> FittedJudges:
    """Every judge, built from all the take windows, with its cross-fitted held-out confusion."""
    if len(windows_by_style) < 2:
        raise ValueError("judging a style needs at least two styles to tell apart")
    return FittedJudges(tuple(windows_by_style),
                        {name: build_judge(name, windows_by_style, parameters) for name in JUDGE_NAMES},
                        {name: held_out_confusion(name, windows_by_style, parameters) for name in JUDGE_NAMES},
                        parameters)
