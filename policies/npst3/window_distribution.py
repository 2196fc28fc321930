"""A batch-level term of the backprop trainer: the energy distance between the distribution of the
Generated windows and the distribution of the demonstration's windows, each window described by its
sorted speeds (mm per step).

Every NPST3 loss scores one episode against one demonstration window drawn at random, so its optimum
is one motion that is closest on average to all of them, and a deterministic actor repeats it: a
cycle. An intent input (intent.py) gives the actor the means to vary, but nothing in those losses
pays for varying. The energy distance (Székely and Rizzo) between the two sets,

    D = 2·E‖X − Y‖ − E‖X − X'‖ − E‖Y − Y'‖,

is zero only when the two distributions are equal, and its −E‖X − X'‖ term pays for Generated
windows that differ from one another as much as the demonstration's do. Not in the thesis.

Sorted speeds do not see order: a cycle whose amplitude varies can match them. A second description,
each window's velocity autocorrelation over its first lags (``velocity_autocorrelation``), does: a cycle
of period p scores near 1 at lag p, the volunteer's takes much lower. The evaluation's periodicity
diagnostic reads the same profile, so a preset that trains on it (``distribution_autocorrelation_weight``)
can no longer be judged by periodicity.
"""

from __future__ import annotations

import torch

EPS = 1e-9  # inside the square root: the distance's gradient at zero (a window against itself) stays finite


def sorted_speed_profiles(windows: torch.Tensor, log_floor_mm: float = 0.0) -> torch.Tensor:
    """(N, T, 3) mm windows -> (N, T - 1) their step lengths, sorted; with ``log_floor_mm`` > 0 their
    log(step length + log_floor_mm) instead (the same order)."""
    speeds = torch.diff(windows, dim=1).norm(dim=2).sort(dim=1).values
    return torch.log(speeds + log_floor_mm) if log_floor_mm > 0 else speeds


def relative_speeds(windows: torch.Tensor, styled: torch.Tensor, floor_mm: float) -> torch.Tensor:
    """(N, T, 3) windows and the (N, T, 3) windows of the motion they style -> (N, T - 1) the step lengths of
    ``windows`` over the mean step length of ``styled`` (at least ``floor_mm``): a take's window styles itself."""
    pace = torch.diff(styled, dim=1).norm(dim=2).mean(dim=1, keepdim=True).clamp(min=floor_mm)
    return torch.diff(windows, dim=1).norm(dim=2) / pace


def pause_share(speeds: torch.Tensor, below: float, softness: float, counted: torch.Tensor | None = None) -> torch.Tensor:
    """The share of ``speeds`` (relative to a pace) under ``below``, each step counted by a logistic of width
    ``softness`` around it (1 well below, 0 well above) so that the share has a gradient; over the steps where
    ``counted`` (a boolean mask of the same shape) is true, all of them without it."""
    slow = torch.sigmoid((below - speeds) / softness)
    if counted is None:
        return slow.mean()
    return (slow * counted).sum() / counted.sum().clamp(min=1)


def sorted_short_profiles(speeds: torch.Tensor, short: int) -> torch.Tensor:
    """(N, S) speeds -> (N · (S // short), short): the runs of ``short`` steps cut end to end from each row's
    newest step back, each sorted."""
    count = speeds.shape[1] // short
    return speeds[:, speeds.shape[1] - count * short:].reshape(-1, short).sort(dim=1).values


def velocity_autocorrelation(windows: torch.Tensor, max_lag: int) -> torch.Tensor:
    """(N, T, 3) windows -> (N, L) their velocity's autocorrelation at lags 1..L, L = min(max_lag, T - 3):
    the velocity with its window mean removed, the dot product over the axes and the overlap, divided by the
    two overlapping parts' norms (so each lag's value lies in [-1, 1])."""
    velocity = torch.diff(windows, dim=1)
    velocity = velocity - velocity.mean(dim=1, keepdim=True)
    lags = range(1, min(max_lag, velocity.shape[1] - 2) + 1)
    return torch.stack([
        (velocity[:, :-lag] * velocity[:, lag:]).sum(dim=(1, 2))
        / ((velocity[:, :-lag] ** 2).sum(dim=(1, 2)) * (velocity[:, lag:] ** 2).sum(dim=(1, 2)) + EPS).sqrt()
        for lag in lags], dim=1)


def trailing_windows(trajectories: torch.Tensor, length: int, every: int) -> torch.Tensor:
    """(B, T, 3) -> the ``length``-sample windows ending at the last sample and every ``every`` samples
    before it, as long as they fit, (B · count, length, 3)."""
    ends = range(trajectories.shape[1], length - 1, -every)
    return torch.cat([trajectories[:, end - length:end] for end in ends])


def _mean_distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    return ((a[:, None] - b[None]) ** 2).sum(dim=2).add(EPS).sqrt().mean()


def energy_distance(x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """The energy distance of two samples (N, D) and (M, D), in the units of their coordinates, divided
    by √D so that it reads as an RMS difference per coordinate."""
    if x.ndim != 2 or y.ndim != 2 or x.shape[1] != y.shape[1] or min(len(x), len(y)) < 2:
        raise ValueError(f"energy distance needs two samples (N, D), (M, D) of at least 2, got "
                         f"{tuple(x.shape)} and {tuple(y.shape)}")
    value = 2 * _mean_distance(x, y) - _mean_distance(x, x) - _mean_distance(y, y)
    return value / x.shape[1] ** 0.5
