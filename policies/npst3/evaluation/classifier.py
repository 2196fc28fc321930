"""A small style classifier over motion windows: a diagnostic, not a judge.

It reads speed, acceleration and jerk statistics, the same quantities as the cpu preset's
``kinematic`` reward term, so a policy trained with that term can satisfy it without moving like the
style; the judges of :mod:`policies.npst3.evaluation.judges` decide instead.

Each (50, 3) window is summarised by kinematic features: how the hand moves (speed, acceleration and
jerk statistics, pauses), not where it goes. Path-shape features (extent, straightness, aspect) were
left out: they describe what the volunteer happened to draw, which the operator decides here, and
they make the classifier worse on held-out demonstration windows (docs/experiments.md).

The classifier is cross-fitted: each take is cut into ``folds`` consecutive blocks in time; one
small MLP per (block, seed) trains on the other blocks, minus ``gap`` windows on either side of the
held-out one so that no held-out window shares a sample with a training window. Every demonstration
window is thus labelled by models that never saw it (the held-out accuracy), and new motion is
labelled by the whole ensemble (mean class probabilities), which is steadier than any one model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from policies.npst3.evaluation.folds import time_folds


def window_features(windows: np.ndarray) -> np.ndarray:
    """(N, T, 3) mm -> (N, F) features."""
    windows = np.asarray(windows, dtype=np.float64)
    speed = np.linalg.norm(np.diff(windows, axis=1), axis=2)
    accel = np.linalg.norm(np.diff(windows, 2, axis=1), axis=2)
    jerk = np.linalg.norm(np.diff(windows, 3, axis=1), axis=2)
    columns = [
        speed.mean(1), speed.std(1), *np.percentile(speed, [10, 50, 90], axis=1), speed.max(1),
        accel.mean(1), accel.std(1), np.percentile(accel, 90, axis=1),
        jerk.mean(1), (speed < 1.0).mean(1),
    ]
    return np.log1p(np.stack(columns, axis=1))


@dataclass
class StyleClassifier:
    styles: tuple[str, ...]
    mean: np.ndarray
    std: np.ndarray
    model: nn.Module

    def probabilities(self, windows: np.ndarray) -> np.ndarray:
        """(N, len(styles)) class probabilities."""
        x = torch.as_tensor((window_features(windows) - self.mean) / self.std, dtype=torch.float32)
        with torch.no_grad():
            return torch.softmax(self.model(x), dim=1).numpy()

    def predict(self, windows: np.ndarray) -> np.ndarray:
        """Indices into ``styles``, (N,)."""
        return self.probabilities(windows).argmax(axis=1)


@dataclass
class ClassifierEnsemble:
    styles: tuple[str, ...]
    members: list[StyleClassifier]
    held_out_accuracy: float  # on demonstration windows, each labelled by the members that never saw it

    def predict(self, windows: np.ndarray) -> np.ndarray:
        """Indices into ``styles``, (N,), from the members' mean class probabilities."""
        return np.mean([m.probabilities(windows) for m in self.members], axis=0).argmax(axis=1)


def train_classifier(windows_by_style: dict[str, np.ndarray], seed: int = 0, hidden: int = 8,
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


def cross_fitted_classifier(windows_by_style: dict[str, np.ndarray], folds: int = 4, seeds: tuple[int, ...] = (0, 1, 2),
                            gap: int = 10) -> ClassifierEnsemble:
    """One classifier per (time fold, seed), and their pooled accuracy on the windows each held out.

    ``gap`` = 10 windows: with the demonstrations' stride of 5 samples, windows 10 apart share no sample."""
    styles = tuple(windows_by_style)
    splits = {s: time_folds(len(w), folds, gap) for s, w in windows_by_style.items()}
    members, correct, total = [], 0, 0
    for fold in range(folds):
        for seed in seeds:
            member = train_classifier({s: w[splits[s][fold][0]] for s, w in windows_by_style.items()}, seed=seed)
            members.append(member)
            for index, (style, windows) in enumerate(windows_by_style.items()):
                labels = member.predict(windows[splits[style][fold][1]])
                correct += int(np.sum(labels == index))
                total += len(labels)
    return ClassifierEnsemble(styles, members, correct / max(total, 1))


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
