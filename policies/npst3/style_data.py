"""Style demonstrations as relative, RT-scaled windows: recorded takes, a user's file, or procedural.

The thesis' takes are one file per style in a folder (``0-happy.log`` ... ``3-angry.log``); their
windows are scaled by one shared factor so that the largest coordinate of all of them fits within RT.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from policies.npst3.motion_generator import STYLES, procedural_style
from policies.npst3.motion_loaders import load_motion
from policies.npst3.presets import Preset
from policies.npst3.trajectories import cut_windows, motion_to_windows, shared_scale

MOTION_SUFFIXES = (".log", ".csv", ".txt", ".npy", ".bvh", ".c3d")


@dataclass(frozen=True)
class StyleData:
    style: str
    windows: np.ndarray  # (N, window_steps, 3) mm, relative, within RT
    source: str  # what the windows came from, for the metadata

    def split(self, holdout_every: int = 5) -> tuple[np.ndarray, np.ndarray]:
        """Every ``holdout_every``-th window held out (train, held_out)."""
        held = np.arange(len(self.windows)) % holdout_every == holdout_every - 1
        return self.windows[~held], self.windows[held]


def file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def find_take(data_dir: str | Path, style: str) -> Path:
    """The take of ``style`` in ``data_dir``: a file named ``<style>.*`` or ``<anything>-<style>.*``."""
    data_dir = Path(data_dir)
    if not data_dir.is_dir():
        raise FileNotFoundError(f"{data_dir}: no such style data folder")
    for path in sorted(data_dir.iterdir()):
        stem = path.stem.lower()
        if path.suffix.lower() in MOTION_SUFFIXES and (stem == style or stem.endswith(f"-{style}")):
            return path
    raise FileNotFoundError(f"{data_dir}: no take for style {style!r} (expected e.g. '{style}.log' or 'N-{style}.log')")


def _windows_of(path: Path, preset: Preset) -> np.ndarray:
    """The take's windows in mm: resampled on its timestamps, or (``style_sampling='every_tenth'``, the
    original code) every 10th sample of the file, whatever the timestamps say."""
    motion = load_motion(path)
    if preset.style_sampling == "every_tenth":
        windows = cut_windows(np.asarray(motion.positions_m)[::10] * 1000.0, preset.window_steps,
                              preset.style_window_stride)
    else:
        windows = motion_to_windows(motion.times_s, motion.positions_m, rate_hz=preset.rate_hz,
                                    max_gap_s=preset.max_gap_s, length=preset.window_steps,
                                    stride=preset.style_window_stride)
    if len(windows) == 0:
        raise ValueError(f"{path}: shorter than one {preset.window_steps}-sample window after resampling")
    return windows


def training_windows(data: StyleData, preset: Preset) -> np.ndarray:
    """The windows a training run draws its style from: all of them, or only window ``style_cut``."""
    if preset.style_cut < 0:
        return data.windows
    if preset.style_cut >= len(data.windows):
        raise ValueError(f"style_cut {preset.style_cut}: the {data.style!r} demonstration has only "
                         f"{len(data.windows)} windows")
    return data.windows[preset.style_cut:preset.style_cut + 1]


def load_style_set(data_dir: str | Path, preset: Preset, styles: tuple[str, ...] = STYLES) -> dict[str, StyleData]:
    """All takes of a folder, scaled together by one shared factor."""
    paths = {style: find_take(data_dir, style) for style in styles}
    raw = {style: _windows_of(path, preset) for style, path in paths.items()}
    factor = shared_scale(np.concatenate(list(raw.values())), preset.robot_threshold_mm)
    return {style: StyleData(style, raw[style] * factor,
                             f"{paths[style].name} (sha256 {file_digest(paths[style])}) in {Path(data_dir).resolve()}")
            for style in styles}


def load_style_file(path: str | Path, preset: Preset, name: str) -> StyleData:
    """A user's own demonstration, scaled on its own to fit within RT."""
    path = Path(path)
    windows = _windows_of(path, preset)
    return StyleData(name, windows * shared_scale(windows, preset.robot_threshold_mm),
                     f"{path.name} (sha256 {file_digest(path)})")


def procedural_style_data(style: str, preset: Preset, seed: int = 0, seconds: float = 40.0) -> StyleData:
    trajectory = procedural_style(style, seconds, seed)
    windows = cut_windows(trajectory, preset.window_steps, preset.style_window_stride)
    return StyleData(style, windows * shared_scale(windows, preset.robot_threshold_mm),
                     f"procedural '{style}' generator (seed {seed}, {seconds:g} s)")


def style_set(data_dir: str | Path | None, preset: Preset, styles: tuple[str, ...] = STYLES,
              seed: int = 0) -> dict[str, StyleData]:
    """Recorded takes when ``data_dir`` is given, the procedural generator otherwise."""
    if data_dir is not None:
        return load_style_set(data_dir, preset, styles)
    return {style: procedural_style_data(style, preset, seed) for style in styles}
