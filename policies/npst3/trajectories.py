"""Trajectory windows as NPST3 sees them: 10 Hz, 50 samples, relative to the first point, in mm.

All arrays are ``(T, 3)`` positions; windows are ``(N, window_steps, 3)``.
"""

from __future__ import annotations

import numpy as np


def split_at_gaps(times_s: np.ndarray, positions: np.ndarray, max_gap_s: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """Split a recording where consecutive timestamps are more than ``max_gap_s`` apart."""
    times_s = np.asarray(times_s, dtype=np.float64)
    positions = np.asarray(positions, dtype=np.float64)
    if times_s.ndim != 1 or positions.shape != (len(times_s), 3):
        raise ValueError(f"expected times (T,) and positions (T, 3), got {times_s.shape} and {positions.shape}")
    order = np.argsort(times_s, kind="stable")
    times_s, positions = times_s[order], positions[order]
    keep = np.concatenate([[True], np.diff(times_s) > 0])  # drop duplicated timestamps
    times_s, positions = times_s[keep], positions[keep]
    cuts = np.flatnonzero(np.diff(times_s) > max_gap_s) + 1
    return [(t, p) for t, p in zip(np.split(times_s, cuts), np.split(positions, cuts)) if len(t) >= 2]


def resample(times_s: np.ndarray, positions: np.ndarray, rate_hz: float = 10.0) -> np.ndarray:
    """Linearly interpolate positions onto a uniform grid starting at the first timestamp."""
    times_s = np.asarray(times_s, dtype=np.float64)
    positions = np.asarray(positions, dtype=np.float64)
    count = int(np.floor((times_s[-1] - times_s[0]) * rate_hz + 1e-9)) + 1
    grid = times_s[0] + np.arange(count) / rate_hz
    return np.stack([np.interp(grid, times_s, positions[:, k]) for k in range(3)], axis=1)


def resample_segments(times_s: np.ndarray, positions: np.ndarray, rate_hz: float = 10.0,
                      max_gap_s: float = 1.0) -> list[np.ndarray]:
    """Resample each gap-free segment of a recording to ``rate_hz``."""
    return [resample(t, p, rate_hz) for t, p in split_at_gaps(times_s, positions, max_gap_s)]


def relative_to_first(window: np.ndarray) -> np.ndarray:
    """Subtract the first point, so every window starts at the origin (works on (T,3) and (N,T,3))."""
    window = np.asarray(window, dtype=np.float64)
    return window - window[..., :1, :]


def cut_windows(positions: np.ndarray, length: int = 50, stride: int = 50) -> np.ndarray:
    """All complete ``length``-sample windows of a (T, 3) trajectory, each relative to its first point."""
    positions = np.asarray(positions, dtype=np.float64)
    starts = range(0, len(positions) - length + 1, stride)
    windows = [positions[s:s + length] for s in starts]
    if not windows:
        return np.zeros((0, length, 3))
    return relative_to_first(np.stack(windows))


def shared_scale(windows: np.ndarray, robot_threshold_mm: float = 300.0) -> float:
    """One factor (<= 1) that brings the largest coordinate of all windows within RT."""
    largest = float(np.max(np.abs(windows))) if np.size(windows) else 0.0
    return 1.0 if largest <= robot_threshold_mm else robot_threshold_mm / largest


def scale_each_to_threshold(windows: np.ndarray, robot_threshold_mm: float = 300.0) -> np.ndarray:
    """Scale down each window whose largest coordinate exceeds RT (windows within RT are unchanged)."""
    windows = np.asarray(windows, dtype=np.float64)
    largest = np.max(np.abs(windows), axis=(1, 2), keepdims=True)
    return windows * np.minimum(1.0, robot_threshold_mm / np.maximum(largest, 1e-12))


def pad(samples: np.ndarray, length: int = 50, align: str = "left") -> np.ndarray:
    """Zero-pad a (t, 3) partial window to (length, 3): samples first ("left") or newest last ("right")."""
    samples = np.asarray(samples, dtype=np.float64).reshape(-1, 3)[-length:]
    out = np.zeros((length, 3))
    if align == "left":
        out[:len(samples)] = samples
    elif align == "right":
        if len(samples):
            out[length - len(samples):] = samples
    else:
        raise ValueError(f"align must be 'left' or 'right', got {align!r}")
    return out


def motion_to_windows(times_s: np.ndarray, positions_m: np.ndarray, *, rate_hz: float = 10.0,
                      max_gap_s: float = 1.0, length: int = 50, stride: int = 50) -> np.ndarray:
    """A recording in metres to relative windows in millimetres (not yet scaled to RT)."""
    segments = resample_segments(times_s, np.asarray(positions_m) * 1000.0, rate_hz, max_gap_s)
    windows = [cut_windows(seg, length, stride) for seg in segments]
    return np.concatenate(windows) if windows else np.zeros((0, length, 3))
