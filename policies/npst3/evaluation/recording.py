"""``npst eval styles --record FILE.rrd``: for each shape and style, the content (the operator), the
generated motion (the executed end effector) and the style take, side by side, so a person can look.

In 3D, shape i is a row (y = -0.6 i m) and each style a block of three columns 0.4 m apart: content,
generated, take (the take's consecutive 5 s windows joined end to start, as long as the shape).
On the ``sim_time`` timeline each has its speed (mm per 0.1 s) as a scalar series, which the
reader of ``npst review`` reads back like any recording.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from policies.npst3.evaluation.evaluate import ShapeRuns

os.environ.setdefault("RERUN_ANALYTICS", "0")

import rerun as rr

TIMELINE = "sim_time"
RATE_HZ = 10.0
COLUMN_M, ROW_M, STYLE_M = 0.4, 0.6, 1.4
PARTS = ("content", "generated", "take")
COLOURS = {"content": (160, 160, 160), "generated": (230, 120, 40), "take": (60, 140, 230)}


def take_trajectory(windows_mm: np.ndarray, window_stride: int, samples: int) -> np.ndarray:
    """A take's windows that share no sample (cut every ``window_stride`` samples), joined end to start,
    cut to ``samples`` (all of the take if it is shorter)."""
    every = max(1, -(-windows_mm.shape[1] // window_stride))  # windows apart that do not overlap
    pieces, end = [], np.zeros(3)
    for window in windows_mm[::every]:
        pieces.append(window + end)
        end = pieces[-1][-1]
        if sum(len(p) for p in pieces) >= samples:
            break
    return np.concatenate(pieces)[:samples]


def record_evaluation(path: str | Path, shapes: list[str], runs: dict[str, ShapeRuns],
                      takes_mm: dict[str, np.ndarray], window_stride: int) -> Path:
    """Write the recording; ``runs``: per style, its policy's runs over ``shapes`` (in that order)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    stream = rr.RecordingStream("npst-eval-styles")
    stream.save(str(path))
    for row, shape in enumerate(shapes):
        for block, (style, style_runs) in enumerate(runs.items()):
            rollout = style_runs.rollouts[row]
            parts = {"content": rollout.operator_mm, "generated": rollout.executed_mm,
                     "take": take_trajectory(takes_mm[style], window_stride, len(rollout.executed_mm))}
            for column, name in enumerate(PARTS):
                origin = np.array([block * STYLE_M + column * COLUMN_M, -row * ROW_M, 0.0])
                entity = f"eval/{shape}/{style}/{name}"
                stream.log(entity, rr.LineStrips3D([origin + parts[name] / 1000.0], colors=[COLOURS[name]]),
                           static=True)
                speeds = np.linalg.norm(np.diff(parts[name], axis=0), axis=1)
                for step, speed in enumerate(speeds, start=1):
                    stream.set_time(TIMELINE, duration=step / RATE_HZ)
                    stream.log(f"{entity}/speed_mm", rr.Scalars([float(speed)]))
    stream.flush()
    stream.disconnect()
    return path
