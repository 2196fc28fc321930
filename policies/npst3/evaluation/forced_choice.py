"""The thesis' forced-choice protocol (its questionnaire, Figure 28), as a judge.

The volunteers of the thesis saw one output per style for the same content and gave each style to
exactly one of them. Here the outputs of a group (one window per style, same content and time) are
given the styles by the assignment of least total cost, found by trying every one (the optimum of
the Hungarian method; n! assignments, n = 4 styles). When several assignments are equally cheap
(the same motion offered for every style, as the controls do), each counts equally, so a judge
that cannot tell the outputs apart scores 1/n, not whatever the tie-breaking order gives.

The cost of giving a style to an output is how far the output's velocity spectrum is from the
style's: the power of the velocity, its mean removed, in a few frequency bands (slow swings to
shake), summed over the three axes (so turning the motion does not change it), in logarithms, its
distance to the median of the style's take windows, each band divided by its within-style spread.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from policies.npst3.evaluation.centroids import centroid_distances, fit_centroids
from policies.npst3.evaluation.parameters import ForcedChoiceParameters

MAX_EXHAUSTIVE = 8  # 8! = 40320 assignments per group; more styles than this are refused


def band_powers(windows: np.ndarray, parameters: ForcedChoiceParameters, rate_hz: float) -> np.ndarray:
    """(N, T, 3) positions -> (N, bands) log power of the velocity fluctuation per band."""
    windows = np.asarray(windows, dtype=np.float64)
    if windows.ndim != 3 or windows.shape[2] != 3 or windows.shape[1] < 4:
        raise ValueError(f"windows must be (N, T >= 4, 3), got {windows.shape}")
    velocity = np.diff(windows, axis=1)
    velocity = velocity - velocity.mean(axis=1, keepdims=True)
    spectrum = (np.abs(np.fft.rfft(velocity, axis=1)) ** 2).sum(axis=2) / velocity.shape[1]
    frequencies = np.fft.rfftfreq(velocity.shape[1], d=1.0 / rate_hz)
    bands = [spectrum[:, (frequencies >= low) & (frequencies < high)].sum(1) for low, high in parameters.bands_hz]
    return np.log(np.stack(bands, axis=1) + parameters.floor)


@dataclass(frozen=True)
class SpectrumJudge:
    name = "forced-choice"
    styles: tuple[str, ...]
    centroids: np.ndarray  # (styles, bands)
    scale: np.ndarray  # (bands,)
    parameters: ForcedChoiceParameters
    rate_hz: float

    def costs(self, windows: np.ndarray) -> np.ndarray:
        """(N, len(styles)): distance of each window's band powers to each style's median."""
        return centroid_distances(band_powers(windows, self.parameters, self.rate_hz), self.centroids, self.scale)


def build_spectrum_judge(windows_by_style: dict[str, np.ndarray], parameters: ForcedChoiceParameters,
                         rate_hz: float) -> SpectrumJudge:
    styles, centroids, scale = fit_centroids(windows_by_style, lambda w: band_powers(w, parameters, rate_hz))
    return SpectrumJudge(styles, centroids, scale, parameters, rate_hz)


def assignment_shares(costs: np.ndarray, tie_tolerance: float) -> np.ndarray:
    """``costs`` (n outputs, n styles) -> (n, n): the share of the least-cost assignments (within
    ``tie_tolerance``) that give style j to output i; each row sums to 1."""
    costs = np.asarray(costs, dtype=np.float64)
    n = costs.shape[0]
    if costs.shape != (n, n) or n == 0:
        raise ValueError(f"forced choice needs a square cost matrix, got {costs.shape}")
    if n > MAX_EXHAUSTIVE:
        raise ValueError(f"forced choice over {n} styles: at most {MAX_EXHAUSTIVE}")
    if not np.all(np.isfinite(costs)):
        raise ValueError("forced-choice costs must be finite")
    permutations = np.array(list(itertools.permutations(range(n))))
    totals = costs[np.arange(n)[None, :], permutations].sum(axis=1)
    best = permutations[totals <= totals.min() + tie_tolerance]
    shares = np.zeros((n, n))
    for permutation in best:
        shares[np.arange(n), permutation] += 1.0
    return shares / len(best)


def forced_choice_confusion(group_costs: np.ndarray, tie_tolerance: float) -> np.ndarray:
    """``group_costs`` (G groups, n outputs, n styles), output i of every group meant as style i ->
    (n, n) expected counts: row i, how often output i was given each style."""
    group_costs = np.asarray(group_costs, dtype=np.float64)
    if group_costs.ndim != 3:
        raise ValueError(f"group costs must be (groups, n, n), got {group_costs.shape}")
    n = group_costs.shape[1]
    return sum((assignment_shares(c, tie_tolerance) for c in group_costs), np.zeros((n, n)))
