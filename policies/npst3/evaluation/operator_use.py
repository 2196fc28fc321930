"""How much a policy's offset from the operator depends on what the operator does: a diagnostic.

The evaluation runs each style on several shapes under one intent seed. A style that is an oscillator added
to the operator's motion draws the same offset (styled target minus operator) on every shape, whatever the
operator does; a style that works on the operator's motion draws a different one on each. For every pair of
shapes the two offset series (after ``skip_steps``, the first window, each centred) are correlated over time
and the three axes together; the figure is the mean over the pairs. Near 1: the offset ignores the operator.
A low figure is not proof of the opposite: one cycle in another phase on each shape reads low too.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from policies.npst3.evaluation.rollout import Rollout


@dataclass(frozen=True)
class OperatorUse:
    correlation: float  # the offsets' mean correlation over every pair of shapes
    lowest: float  # the pair least alike


def operator_use(runs: list[Rollout], skip_steps: int) -> OperatorUse | None:
    """None with fewer than two runs longer than ``skip_steps``; runs of unequal length are compared over the
    shorter one's steps."""
    offsets = [run.targets_mm[skip_steps:] - run.operator_mm[skip_steps:] for run in runs
               if len(run.operator_mm) > skip_steps + 1]
    if len(offsets) < 2:
        return None
    steps = min(len(offset) for offset in offsets)
    centred = [offset[:steps] - offset[:steps].mean(axis=0) for offset in offsets]
    correlations = []
    for a, b in combinations(centred, 2):
        scale = np.sqrt((a * a).sum() * (b * b).sum())
        correlations.append(float((a * b).sum() / scale) if scale > 0 else 0.0)
    return OperatorUse(float(np.mean(correlations)), float(np.min(correlations)))
