"""A small style classifier over motion windows, used to measure how recognisable a style is.

Each (50, 3) window is summarised by content-independent kinematic features (speed, acceleration
and jerk statistics, pauses, path straightness, extent) and labelled by a small MLP. Windows cut
with overlap are split in time (the last part of each take held out, with a gap so no held-out
window shares a sample with a training one), so the held-out accuracy is honest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn


def window_features(windows: np.ndarray) -> np.ndarray:
    """(N, T, 3) mm -> (N, F) features."""
    windows = np.asarray(windows, dtype=np.float64)
    speed = np.linalg.norm(np.diff(windows, axis=1), axis=2)
    accel = np.linalg.norm(np.diff(windows, 2, axis=1), axis=2)
    jerk = np.linalg.norm(np.diff(windows, 3, axis=1), axis=2)
    path = speed.sum(axis=1)
    displacement = np.linalg.norm(windows[:, -1] - windows[:, 0], axis=1)
    extent = np.ptp(windows, axis=1)
    columns = [
        speed.mean(1), speed.std(1), *np.percentile(speed, [10, 50, 90], axis=1), speed.max(1),
        accel.mean(1), accel.std(1), np.percentile(accel, 90, axis=1),
        jerk.mean(1), (speed < 1.0).mean(1), displacement / np.maximum(path, 1e-6),
        np.linalg.norm(extent, axis=1), extent.max(1) / np.maximum(extent.min(1), 1.0),
    ]
    return np.log1p(np.abs(np.stack(columns, axis=1)))


def temporal_split(windows: np.ndarray, held_fraction: float = 0.25, gap: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """(train, held_out): the last ``held_fraction`` of the windows, ``gap`` windows dropped in between."""
    count = len(windows)
    held_count = max(1, int(round(count * held_fraction)))
    train_end = max(1, count - held_count - gap)
    return windows[:train_end], windows[count - held_count:]


@dataclass
class StyleClassifier:
    styles: tuple[str, ...]
    mean: np.ndarray
    std: np.ndarray
    model: nn.Module

    def predict(self, windows: np.ndarray) -> np.ndarray:
        """Indices into ``styles``, (N,)."""
        x = torch.as_tensor((window_features(windows) - self.mean) / self.std, dtype=torch.float32)
        with torch.no_grad():
            return self.model(x).argmax(dim=1).numpy()


def train_classifier(windows_by_style: dict[str, np.ndarray], seed: int = 0, hidden: int = 32,
                     epochs: int = 400, lr: float = 1e-2, weight_decay: float = 1e-3) -> StyleClassifier:
    torch.manual_seed(seed)
    styles = tuple(windows_by_style)
    features = np.concatenate([window_features(w) for w in windows_by_style.values()])
    labels = np.concatenate([np.full(len(w), i) for i, w in enumerate(windows_by_style.values())])
    mean, std = features.mean(0), features.std(0) + 1e-6
    x = torch.as_tensor((features - mean) / std, dtype=torch.float32)
    y = torch.as_tensor(labels, dtype=torch.long)
    counts = np.bincount(labels, minlength=len(styles))
    class_weight = torch.as_tensor(len(labels) / (len(styles) * np.maximum(counts, 1)), dtype=torch.float32)
    model = nn.Sequential(nn.Linear(x.shape[1], hidden), nn.ReLU(), nn.Linear(hidden, len(styles)))
    optimizer = torch.optim.Adam(model.parameters(), lr=lr, weight_decay=weight_decay)
    for _ in range(epochs):
        loss = nn.functional.cross_entropy(model(x), y, weight=class_weight)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    return StyleClassifier(styles, mean, std, model.eval())


def confusion_matrix(true: np.ndarray, predicted: np.ndarray, classes: int) -> np.ndarray:
    matrix = np.zeros((classes, classes), dtype=np.int64)
    np.add.at(matrix, (np.asarray(true), np.asarray(predicted)), 1)
    return matrix


def format_confusion(matrix: np.ndarray, styles: tuple[str, ...], title: str) -> str:
    """Rows: the intended style; columns: the recognised one, in % of the row (as the thesis' Figure 28)."""
    percent = 100.0 * matrix / np.maximum(matrix.sum(axis=1, keepdims=True), 1)
    width = max(8, *(len(s) + 2 for s in styles))
    lines = [title, "intended \\ recognised".ljust(22) + "".join(s.rjust(width) for s in styles)]
    for i, style in enumerate(styles):
        lines.append(style.ljust(22) + "".join(f"{percent[i, j]:{width - 1}.0f}%" for j in range(len(styles))))
    diagonal = 100.0 * np.trace(matrix) / max(matrix.sum(), 1)
    lines.append(f"recognised as intended (diagonal): {diagonal:.0f}%")
    return "\n".join(lines)
