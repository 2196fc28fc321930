"""Loader for the cgda-icra2018 kinesthetic demonstrations (the only I/O in this package).

Layout under ``root``: ``<action>/<stream>/reduced-data-<k>.csv``, space separated, no header, one sample
per line: a YARP id, a timestamp in seconds, then the stream's values:
- ``paintSquaresOnScreen``: the painted percentage of the wall;
- ``teo/rightArm``, ``teo/leftArm``: end-effector x, y, z [m] and an axis-angle orientation;
- ``jr3``: Fx, Fy, Fz [N], Tx, Ty, Tz [N m] at the right wrist.
The data are read from wherever they are; nothing here copies them.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from policies.cgda.features import FeatureTrajectory

PAINT_STREAM = "paintSquaresOnScreen"
FORCE_STREAM = "jr3"
RIGHT_ARM_STREAM = "teo/rightArm"


class DemonstrationsMissing(FileNotFoundError):
    """The demonstrations folder (or one action or stream in it) is not there."""


def read_stream(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(timestamps (K,), values (K, v)) of one stream file, sorted by time, duplicates of a time dropped."""
    rows = np.loadtxt(path, ndmin=2)
    if rows.shape[1] < 3:
        raise ValueError(f"{path}: expected an id, a timestamp and at least one value per line")
    order = np.argsort(rows[:, 1], kind="stable")
    rows = rows[order]
    keep = np.concatenate([[True], np.diff(rows[:, 1]) > 0])
    return rows[keep, 1], rows[keep, 2:]


def demonstration_files(root: str | Path, action: str, stream: str = PAINT_STREAM) -> list[Path]:
    folder = Path(root) / action / stream
    if not folder.is_dir():
        raise DemonstrationsMissing(f"no demonstrations at {folder}")
    files = sorted(folder.glob("reduced-data-*.csv"), key=lambda p: int(re.findall(r"\d+", p.stem)[-1]))
    if not files:
        raise DemonstrationsMissing(f"no reduced-data-*.csv in {folder}")
    return files


def load_demonstrations(root: str | Path, action: str = "paint", stream: str = PAINT_STREAM,
                        columns: list[int] | None = None) -> list[FeatureTrajectory]:
    """One feature trajectory per demonstration of ``action``, from one stream (``columns`` of its values,
    all of them by default), times in seconds from the demonstration's first sample."""
    demonstrations = []
    for path in demonstration_files(root, action, stream):
        times, values = read_stream(path)
        if columns is not None:
            values = values[:, columns]
        demonstrations.append(FeatureTrajectory(times - times[0], values, name=f"{action}/{stream}/{path.name}"))
    return demonstrations
