import numpy as np
import pytest

from policies.npst3.trajectories import (
    cut_windows,
    motion_to_windows,
    pad,
    relative_to_first,
    resample,
    resample_segments,
    scale_each_to_threshold,
    shared_scale,
    split_at_gaps,
)


def test_resample_uses_timestamps():
    times = np.array([0.0, 0.013, 0.05, 0.21, 0.3])
    positions = np.stack([times * 100, np.zeros(5), np.zeros(5)], axis=1)  # x = 100 t
    out = resample(times, positions, 10.0)
    np.testing.assert_allclose(out[:, 0], [0.0, 10.0, 20.0, 30.0], atol=1e-9)


def test_gaps_split_segments_and_unsorted_duplicates_are_handled():
    times = np.array([0.0, 0.1, 0.2, 3.0, 3.1, 3.1, 3.2])
    positions = np.arange(21, dtype=float).reshape(7, 3)
    segments = split_at_gaps(times, positions, max_gap_s=1.0)
    assert [len(t) for t, _ in segments] == [3, 3]
    assert [len(s) for s in resample_segments(times[::-1], positions[::-1], 10.0, 1.0)] == [3, 3]


def test_windows_are_relative_and_padding_aligns():
    track = np.cumsum(np.ones((120, 3)), axis=0) + 5.0
    windows = cut_windows(track, 50, 25)
    assert windows.shape == (3, 50, 3)
    np.testing.assert_allclose(windows[:, 0], 0.0)
    np.testing.assert_allclose(relative_to_first(track[:4])[-1], [3, 3, 3])
    part = np.ones((3, 3))
    assert pad(part, 5, "left")[:3].sum() == 9 and pad(part, 5, "left")[3:].sum() == 0
    assert pad(part, 5, "right")[2:].sum() == 9 and pad(part, 5, "right")[:2].sum() == 0
    with pytest.raises(ValueError):
        pad(part, 5, "middle")


def test_rt_scaling():
    windows = np.zeros((2, 50, 3))
    windows[0, 10, 1] = 600.0
    windows[1, 10, 1] = 100.0
    assert shared_scale(windows, 300.0) == 0.5
    scaled = scale_each_to_threshold(windows, 300.0)
    assert scaled[0, 10, 1] == 300.0 and scaled[1, 10, 1] == 100.0


def test_motion_to_windows_converts_to_mm():
    times = np.arange(0, 6.0, 0.01)
    positions = np.stack([times, np.zeros_like(times), np.zeros_like(times)], axis=1)  # 1 m/s
    windows = motion_to_windows(times, positions, length=50, stride=10)
    assert windows.shape[1:] == (50, 3)
    np.testing.assert_allclose(windows[0, 1, 0], 100.0, atol=1e-6)  # 0.1 s at 1 m/s
