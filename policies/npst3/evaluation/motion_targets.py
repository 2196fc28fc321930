"""The motion targets of a style (issue 11, part 3), measured on the executed end effector.

For one run (a :class:`~policies.npst3.evaluation.rollout.Rollout`):

- continuity: the largest step (distance moved in 0.1 s) into a window's first sample, over the
  median step. Where the policy opens no window after its first (sliding windows, controls) there is
  no restart to jump at, and the largest step anywhere measures the style's own spread of speeds
  (the volunteer's takes score up to about 2 on it). So there the figure asks whether the 5 s marks
  where a restarting policy would open a window (after each :func:`window_ends`) are different from
  any other instant: the mean step at the marks over the mean step, about 1 where they are not. It
  still catches what a sliding policy could do there, such as a change when its window first fills.
  The largest step of all over the median is kept beside it as a diagnostic;
- frozen share: the steps where the offset from the operator changes by less than ``frozen_mm``;
- pinned share: the steps where the offset is within ``pinned_mm`` of the limit the policy can reach on any axis
  (for a squash, the largest offset its largest action holds, :func:`reachable_limits_mm`);
- speed and acceleration: the Wasserstein-1 distance of their distributions at 10 Hz to the style
  take's, as a ratio to the unstyled operator's distance;
- content: the mean distance to the operator, and the distance at window ends (endpoint);
- smoothness: the log dimensionless jerk of 5 s windows, against the range of the take's windows;
- tonality, a diagnostic beside them: the share of a 5 s window's velocity power within
  ``TONALITY_BAND_HZ`` of its strongest frequency, median over windows, against the take's. A steady
  cycle scores near 1; the volunteer's takes are broader. No reward term reads it. The executed motion
  carries the operator's path, and a looped shape is itself tonal, so the offset from the operator (what
  the style adds) and the operator's own motion on the same shapes are given beside it;
- periodicity, a second diagnostic: a cycle that is not a sine (a triangle, a sawtooth) spreads its power
  over harmonics and scores a lower tonality, yet repeats itself as exactly. Per 5 s window, the velocity's
  autocorrelation (normalised over each lag's overlap), its largest value at a lag past its first negative
  one and within ``PERIODICITY_MAX_LAG`` samples: near 1 where the window repeats itself with a period
  under 2.5 s, low for motion that does not (the volunteer's takes score 0.1 to 0.35).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch

from policies.npst3.actions import held_offset_mm
from policies.npst3.evaluation.rollout import RATE_HZ, Rollout
from policies.npst3.trajectories import cut_windows
from policies.npst3.window_distribution import velocity_autocorrelation

WINDOW = 50  # samples of the windows the smoothness is measured on (5 s)
TONALITY_BAND_HZ = 0.25  # one frequency bin of a 5 s window (0.2 Hz) either side of its peak
PERIODICITY_MAX_LAG = 25  # samples (2.5 s): half a 5 s window, so every lag has as many samples to compare


@dataclass(frozen=True)
class MotionTargets:
    """The thresholds a style must meet (issue 11, part 3)."""

    continuity_ratio: float = 1.5  # largest window-start step / median step (marks: mean mark step / mean step), at most
    frozen_mm: float = 1.0  # an offset change below this in 0.1 s counts as frozen
    frozen_share: float = 0.20  # at most
    pinned_mm: float = 1.0  # an offset within this of the limit counts as pinned
    pinned_share: float = 0.05  # at most
    distribution_ratio: float = 0.5  # W1 to the take, over the operator's W1, at most (speed and acceleration)
    content_mean_mm: float = 40.0  # at most
    endpoint_mm: float = 30.0  # at most

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not value > 0:
                raise ValueError(f"motion target {name} must be positive, got {value}")


MOTION_TARGETS = MotionTargets()


def wasserstein_1(a: np.ndarray, b: np.ndarray) -> float:
    """W1 distance between two 1-D empirical distributions (the area between their quantile functions)."""
    a, b = np.sort(np.ravel(a)), np.sort(np.ravel(b))
    if len(a) == 0 or len(b) == 0:
        raise ValueError("W1 needs two non-empty samples")
    values = np.concatenate([a, b])
    values.sort()
    cdf_a = np.searchsorted(a, values[:-1], side="right") / len(a)
    cdf_b = np.searchsorted(b, values[:-1], side="right") / len(b)
    return float(np.sum(np.abs(cdf_a - cdf_b) * np.diff(values)))


def speeds(trajectory_mm: np.ndarray) -> np.ndarray:
    """mm per 0.1 s of a (T, 3) trajectory or (N, T, 3) windows, flattened."""
    return np.linalg.norm(np.diff(trajectory_mm, axis=-2), axis=-1).ravel()


def accelerations(trajectory_mm: np.ndarray) -> np.ndarray:
    """mm per (0.1 s)^2, flattened."""
    return np.linalg.norm(np.diff(trajectory_mm, 2, axis=-2), axis=-1).ravel()


def log_dimensionless_jerk(windows_mm: np.ndarray, rate_hz: float = RATE_HZ) -> np.ndarray:
    """-ln(D^3 / v_peak^2 * integral |jerk|^2 dt) per (N, T, 3) window (closer to 0: smoother)."""
    windows_mm = np.asarray(windows_mm, dtype=np.float64)
    dt = 1.0 / rate_hz
    duration = (windows_mm.shape[1] - 1) * dt
    peak = np.linalg.norm(np.diff(windows_mm, axis=1), axis=2).max(axis=1) / dt
    jerk = np.linalg.norm(np.diff(windows_mm, 3, axis=1), axis=2) / dt ** 3
    integral = np.sum(jerk ** 2, axis=1) * dt
    with np.errstate(divide="ignore"):
        return -np.log(duration ** 3 / np.maximum(peak, 1e-9) ** 2 * np.maximum(integral, 1e-12))


def tonality(windows_mm: np.ndarray, rate_hz: float = RATE_HZ, band_hz: float = TONALITY_BAND_HZ) -> np.ndarray:
    """Per (N, T, 3) window: the share of its velocity's power (mean removed, Hann-tapered, summed
    over the axes) within ``band_hz`` of its strongest non-zero frequency; 1 for a pure sine."""
    windows_mm = np.asarray(windows_mm, dtype=np.float64)
    if len(windows_mm) == 0:
        return np.zeros(0)
    velocity = np.diff(windows_mm, axis=1)
    velocity = (velocity - velocity.mean(axis=1, keepdims=True)) * np.hanning(velocity.shape[1])[None, :, None]
    power = (np.abs(np.fft.rfft(velocity, axis=1)) ** 2).sum(axis=2)
    frequencies = np.fft.rfftfreq(velocity.shape[1], 1.0 / rate_hz)
    peak = frequencies[1 + power[:, 1:].argmax(axis=1)]
    near = np.abs(frequencies[None, :] - peak[:, None]) <= band_hz + 1e-9
    return (power * near).sum(axis=1) / np.maximum(power.sum(axis=1), 1e-12)


def periodicity(windows_mm: np.ndarray, max_lag: int = PERIODICITY_MAX_LAG) -> np.ndarray:
    """Per (N, T, 3) window: the largest autocorrelation of its velocity (mean removed, the dot product
    over the axes, normalised by the two overlapping parts' norms) at a lag after its first negative
    value and at most ``max_lag``; 0 where it never turns negative (no return within the window)."""
    windows_mm = np.asarray(windows_mm, dtype=np.float64)
    if len(windows_mm) == 0:
        return np.zeros(0)
    correlation = velocity_autocorrelation(torch.as_tensor(windows_mm), max_lag).numpy()
    negative = correlation < 0
    after_first_negative = np.cumsum(negative, axis=1) > 0
    return np.where(after_first_negative, correlation, -np.inf).max(axis=1).clip(min=0.0)


def reachable_limits_mm(policy: object) -> np.ndarray | None:
    """The per-axis offset a policy can reach at each place in its window: its ``offset_limits_mm``, except
    that a squash never reaches its limit L, so there it is the largest offset its largest action can hold
    (:func:`~policies.npst3.actions.held_offset_mm`, 2.8 mm under L for the shipped settings). Resting there
    is as pinned as resting at a clip's wall. None where the policy has no limits."""
    limits = getattr(policy, "offset_limits_mm", None)
    if not limits:
        return None
    # the tempo mode's own push adds to the action's, so its reachable offset depends on the operator: it keeps L
    if getattr(policy, "action_mode", None) == "squashed_velocity":
        action = float(policy.max_action_mm)  # type: ignore[attr-defined]  # an Actor, whose mode says it has one
        leak = float(getattr(policy, "offset_leak", 1.0))
        held = {limit: held_offset_mm(limit, action, leak) for limit in set(limits)}  # a fixed point each, once
        limits = [held[limit] for limit in limits]
    return np.asarray(limits, dtype=np.float64)


def limit_per_step(policy: object, rollout: Rollout, fallback_mm: float = float("inf")) -> np.ndarray:
    """The per-axis offset limit in force at each step: the policy's reachable limit (by the step's place in
    its window, :func:`reachable_limits_mm`), or ``fallback_mm`` where the policy has none (a control: its box)."""
    limits = reachable_limits_mm(policy)
    if limits is None:
        return np.full(len(rollout.executed_mm), fallback_mm)
    return limits[np.minimum(rollout.window_steps_in, len(limits) - 1)]


def window_ends(rollout: Rollout) -> np.ndarray:
    """Steps that end a window: each one before a window start, or every ``WINDOW - 1`` steps where
    the policy opens no windows (sliding windows, controls)."""
    starts = np.flatnonzero(rollout.window_starts)
    if len(starts) > 1:
        return starts[1:] - 1
    return np.arange(WINDOW - 1, len(rollout.executed_mm), WINDOW - 1)


@dataclass
class RunFigures:
    """One run's raw figures (pooled over shapes by :func:`pool`)."""

    boundary_ratio: float  # largest step into a window start / median step; marks: mean mark step / mean step
    boundary_kind: str  # "boundary" or "marks"
    mark_steps: np.ndarray  # marks only: each step at a 5 s mark over the run's mean step (pooled by :func:`pool`)
    largest_ratio: float
    frozen_share: float
    pinned_share: float
    distance_mm: np.ndarray
    end_distance_mm: np.ndarray
    speeds: np.ndarray
    accelerations: np.ndarray
    operator_speeds: np.ndarray
    operator_accelerations: np.ndarray
    ldj: np.ndarray
    tonality: np.ndarray
    offset_tonality: np.ndarray
    operator_tonality: np.ndarray
    periodicity: np.ndarray
    offset_periodicity: np.ndarray
    operator_periodicity: np.ndarray


def run_figures(rollout: Rollout, limits_mm: np.ndarray, targets: MotionTargets = MOTION_TARGETS) -> RunFigures:
    executed, operator = rollout.executed_mm, rollout.operator_mm
    steps = np.linalg.norm(np.diff(executed[1:], axis=0), axis=1)  # from the first styled sample on
    median = max(float(np.median(steps)), 1e-9)
    boundaries = np.flatnonzero(rollout.window_starts)[1:]  # the first start is the run's start
    kind = "boundary" if len(boundaries) else "marks"
    if not len(boundaries):
        boundaries = window_ends(rollout) + 1
        boundaries = boundaries[boundaries < len(executed)]
    boundary_steps = np.linalg.norm(executed[boundaries] - executed[boundaries - 1], axis=1)
    if kind == "marks":
        mark_steps = boundary_steps / max(float(steps.mean()), 1e-9)
        ratio = float(mark_steps.mean()) if len(mark_steps) else float("nan")
    else:
        mark_steps = np.zeros(0)
        ratio = float(boundary_steps.max() / median)
    offset = executed - operator
    change = np.linalg.norm(np.diff(offset[1:], axis=0), axis=1)
    pinned = np.any(np.abs(offset[1:]) >= limits_mm[1:, None] - targets.pinned_mm, axis=1)
    ends = window_ends(rollout)
    windows = cut_windows(executed, WINDOW, WINDOW)
    halves = {name: cut_windows(motion, WINDOW, WINDOW // 2)
              for name, motion in (("executed", executed), ("offset", offset), ("operator", operator))}
    return RunFigures(
        boundary_ratio=ratio, boundary_kind=kind, mark_steps=mark_steps, largest_ratio=float(steps.max() / median),
        frozen_share=float(np.mean(change < targets.frozen_mm)), pinned_share=float(np.mean(pinned)), distance_mm=np.linalg.norm(offset, axis=1),
        end_distance_mm=np.linalg.norm(offset[ends], axis=1), speeds=speeds(executed),
        accelerations=accelerations(executed), operator_speeds=speeds(operator),
        operator_accelerations=accelerations(operator), ldj=log_dimensionless_jerk(windows),
        tonality=tonality(halves["executed"]), offset_tonality=tonality(halves["offset"]),
        operator_tonality=tonality(halves["operator"]), periodicity=periodicity(halves["executed"]),
        offset_periodicity=periodicity(halves["offset"]), operator_periodicity=periodicity(halves["operator"]))


@dataclass
class MotionFigures:
    continuity_ratio: float
    continuity_kind: str  # "boundary" (steps into a window start) or "marks" (no window starts: the 5 s marks against any instant)
    largest_ratio: float  # the largest step of all over the median, the worst run's (a diagnostic)
    frozen_share: float
    pinned_share: float
    speed_w1_mm: float
    speed_w1_operator_mm: float
    acceleration_w1_mm: float
    acceleration_w1_operator_mm: float
    content_mean_mm: float
    endpoint_mm: float
    ldj_median: float
    ldj_take_range: tuple[float, float]
    tonality_median: float = float("nan")  # a diagnostic, not a target
    tonality_take: float = float("nan")
    tonality_offset: float = float("nan")  # of the offset from the operator
    tonality_operator: float = float("nan")  # of the operator's own motion on the same shapes
    periodicity_median: float = float("nan")  # diagnostics like the tonality, by :func:`periodicity`
    periodicity_take: float = float("nan")
    periodicity_offset: float = float("nan")
    periodicity_operator: float = float("nan")

    @property
    def speed_ratio(self) -> float:
        return self.speed_w1_mm / max(self.speed_w1_operator_mm, 1e-9)

    @property
    def acceleration_ratio(self) -> float:
        return self.acceleration_w1_mm / max(self.acceleration_w1_operator_mm, 1e-9)

    def checks(self, targets: MotionTargets = MOTION_TARGETS) -> dict[str, bool]:
        low, high = self.ldj_take_range
        return {"continuity": self.continuity_ratio <= targets.continuity_ratio,
                "frozen": self.frozen_share <= targets.frozen_share,
                "pinned": self.pinned_share <= targets.pinned_share,
                "speed": self.speed_ratio <= targets.distribution_ratio,
                "acceleration": self.acceleration_ratio <= targets.distribution_ratio,
                "content": self.content_mean_mm <= targets.content_mean_mm,
                "endpoint": self.endpoint_mm <= targets.endpoint_mm,
                "smoothness": low <= self.ldj_median <= high}

    def meets(self, targets: MotionTargets = MOTION_TARGETS) -> bool:
        return all(self.checks(targets).values())

    def to_dict(self) -> dict:
        return asdict(self) | {"speed_ratio": self.speed_ratio, "acceleration_ratio": self.acceleration_ratio,
                               "checks": self.checks()}


def pool(runs: list[RunFigures], take_windows_mm: np.ndarray) -> MotionFigures:
    """One style's figures over its runs (shapes): shares and distributions pooled; continuity the worst
    run's at window starts, or the marks of all runs pooled where no run opens a window."""
    if not runs:
        raise ValueError("no runs to pool")
    kinds = {r.boundary_kind for r in runs}
    if "boundary" in kinds:
        boundary = [r.boundary_ratio for r in runs if r.boundary_kind == "boundary"]
        continuity = max(boundary)
    else:
        marks = np.concatenate([r.mark_steps for r in runs])
        continuity = float(marks.mean()) if len(marks) else float("nan")
    take_speeds, take_accelerations = speeds(take_windows_mm), accelerations(take_windows_mm)
    join = lambda key: np.concatenate([getattr(r, key) for r in runs])  # noqa: E731
    median_or_nan = lambda values: float(np.median(values)) if len(values) else float("nan")  # noqa: E731
    take_ldj = log_dimensionless_jerk(take_windows_mm)
    end_distances = join("end_distance_mm")
    return MotionFigures(
        continuity_ratio=continuity,
        continuity_kind="boundary" if "boundary" in kinds else "marks",
        largest_ratio=max(r.largest_ratio for r in runs),
        frozen_share=float(np.mean([r.frozen_share for r in runs])),
        pinned_share=float(np.mean([r.pinned_share for r in runs])),
        speed_w1_mm=wasserstein_1(join("speeds"), take_speeds),
        speed_w1_operator_mm=wasserstein_1(join("operator_speeds"), take_speeds),
        acceleration_w1_mm=wasserstein_1(join("accelerations"), take_accelerations),
        acceleration_w1_operator_mm=wasserstein_1(join("operator_accelerations"), take_accelerations),
        content_mean_mm=float(join("distance_mm").mean()),
        endpoint_mm=float(end_distances.mean()) if len(end_distances) else 0.0,
        ldj_median=median_or_nan(join("ldj")),
        ldj_take_range=(float(take_ldj.min()), float(take_ldj.max())),
        tonality_median=median_or_nan(join("tonality")),
        tonality_take=median_or_nan(tonality(take_windows_mm)),
        tonality_offset=median_or_nan(join("offset_tonality")),
        tonality_operator=median_or_nan(join("operator_tonality")),
        periodicity_median=median_or_nan(join("periodicity")),
        periodicity_take=median_or_nan(periodicity(take_windows_mm)),
        periodicity_offset=median_or_nan(join("offset_periodicity")),
        periodicity_operator=median_or_nan(join("operator_periodicity")))
