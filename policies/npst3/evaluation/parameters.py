"""Every number the judges use, frozen here and committed before any policy is chosen with them.

A judge that is tuned after seeing which policy it favours is one more reward to learn; so these
values are set once, from the demonstrations alone (the judges' held-out accuracy on the takes),
and are not to be changed to move a policy's score. ``npst eval styles`` prints them with its figures.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class DtwJudgeParameters:
    """Nearest-neighbour matching of speed profiles under dynamic time warping."""

    band: int = 5  # Sakoe-Chiba half-width in samples: 0.5 s of warping either way
    neighbours: int = 3  # a style's cost is the mean DTW distance to its k nearest take windows

    def __post_init__(self) -> None:
        if self.band < 0:
            raise ValueError(f"dtw band must be 0 or more, got {self.band}")
        if self.neighbours < 1:
            raise ValueError(f"dtw neighbours must be at least 1, got {self.neighbours}")


@dataclass(frozen=True)
class LabanJudgeParameters:
    """Laban Effort (Weight, Time, Space, Flow) compared with each style's median by nearest centroid."""

    min_path_mm: float = 1.0  # a window that travels less than this has directness 1 (it did not wander)
    floor: float = 1e-3  # added before logarithms, in the descriptors' units, so that a still window stays finite

    def __post_init__(self) -> None:
        if self.min_path_mm <= 0 or self.floor <= 0:
            raise ValueError("laban min_path_mm and floor must be positive")


@dataclass(frozen=True)
class GeometryJudgeParameters:
    """The path's turning and thickness, compared with each style's median by nearest centroid. Its two
    descriptors were chosen among five shape descriptors (also directness over 5 s and over 1 s, and
    flatness) by held-out accuracy on the takes alone, before any policy was judged with it."""

    min_step_mm: float = 0.2  # steps shorter than this (2 mm/s at 10 Hz) have no direction to turn from
    min_spread_mm2: float = 1e-6  # a window that does not move has thickness 0

    def __post_init__(self) -> None:
        if self.min_step_mm <= 0 or self.min_spread_mm2 <= 0:
            raise ValueError("geometry min_step_mm and min_spread_mm2 must be positive")


@dataclass(frozen=True)
class ForcedChoiceParameters:
    """The thesis' questionnaire protocol (Figure 28), automated: each style is given exactly once among
    one output per style for the same content; the cost of giving a style to an output is the distance
    of the output's velocity spectrum to the style's."""

    bands_hz: tuple[tuple[float, float], ...] = ((0.0, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 3.5), (3.5, 5.01))
    floor: float = 1e-3  # (mm per step)^2, added to each band's power before its logarithm
    tie_tolerance: float = 1e-9  # assignments whose total costs differ by less are equally good

    def __post_init__(self) -> None:
        if not self.bands_hz or any(low >= high or low < 0 for low, high in self.bands_hz):
            raise ValueError(f"forced-choice bands must be non-empty (low, high) pairs, got {self.bands_hz}")
        if self.floor <= 0 or self.tie_tolerance < 0:
            raise ValueError("forced-choice floor must be positive and tie_tolerance 0 or more")


@dataclass(frozen=True)
class JudgeParameters:
    rate_hz: float = 10.0  # the windows' sample rate
    folds: int = 4  # each take is cut into this many blocks in time; each judge is cross-fitted over them
    gap: int = 10  # windows left out either side of a held-out block (10 x stride 5 = one 50-sample window)
    dtw: DtwJudgeParameters = field(default_factory=DtwJudgeParameters)
    laban: LabanJudgeParameters = field(default_factory=LabanJudgeParameters)
    forced_choice: ForcedChoiceParameters = field(default_factory=ForcedChoiceParameters)
    geometry: GeometryJudgeParameters = field(default_factory=GeometryJudgeParameters)
    # The nearest-style judges (DTW, Laban, geometry) may answer "no style": a window farther from its
    # nearest style than this quantile of that style's own held-out take windows is recognised as none,
    # so motion unlike every take is not given the least unlike style by elimination. 0.95: one real
    # take window in twenty is turned away. None: every window is given its nearest style.
    reject_quantile: float | None = 0.95

    def __post_init__(self) -> None:
        if self.rate_hz <= 0:
            raise ValueError(f"rate_hz must be positive, got {self.rate_hz}")
        if self.reject_quantile is not None and not 0.0 < self.reject_quantile <= 1.0:
            raise ValueError(f"reject_quantile must be in (0, 1] or None, got {self.reject_quantile}")
        if self.folds < 2 or self.gap < 0:
            raise ValueError(f"need folds >= 2 and gap >= 0, got {self.folds} and {self.gap}")


JUDGE_PARAMETERS = JudgeParameters()
