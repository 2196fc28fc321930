"""The Rerun recording of ``npst bench npst --record FILE.rrd`` (Figures 22 and 23).

Entities, one timeline ``step`` per episode:

- ``<task>/<row>/seed<N>/frame``: the game's frames (Figure 22's catch-ball frames);
- ``<task>/<row>/seed<N>/q/content/<action>`` and ``.../q/policy/<action>``: the Q-values of Content
  and of the acting policy (Generated for the NPST rows) at each step;
- ``<task>/<row>/seed<N>/l_content`` and ``.../l_style``: the two losses per step;
- ``grid/heatmap/<row>``: visit counts over the runs (Figure 23), as a colour image, 16 x 16, the
  target outlined;
- ``<task>/table``: the printed table as a text document.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from policies.npst.algorithm8 import Episode
from policies.npst.games import CATCH_ACTIONS, GRID_ACTIONS

os.environ.setdefault("RERUN_ANALYTICS", "0")
import rerun as rr


def _slug(label: str) -> str:
    return label.lower().replace(" ", "_")


def heat_image(counts: np.ndarray, target: tuple[int, int] | None = None, scale: int = 8) -> np.ndarray:
    """Visit counts as an RGB image: dark blue (never) to yellow (most), each cell ``scale`` pixels."""
    peak = counts.max()
    level = counts / peak if peak > 0 else counts.astype(float)
    rgb = np.stack([level, np.sqrt(level) * 0.9, 0.35 * (1.0 - level) + 0.1 * (counts > 0)], axis=-1)
    image = np.kron((rgb * 255).astype(np.uint8), np.ones((scale, scale, 1), np.uint8))
    if target is not None:
        r, c = target
        block = image[r * scale:(r + 1) * scale, c * scale:(c + 1) * scale]
        block[[0, -1], :] = (255, 64, 64)
        block[:, [0, -1]] = (255, 64, 64)
    return image


def visit_counts(episodes: list[Episode], shape: tuple[int, int]) -> np.ndarray:
    counts = np.zeros(shape)
    for episode in episodes:
        for position in episode.positions:
            counts[position[0], position[1]] += 1
    return counts


class NpstRecording:
    def __init__(self, path: Path) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        self.path = Path(path)
        self.stream = rr.RecordingStream("npst-bench-npst")
        self.stream.save(str(path))

    def episode(self, task: str, episode: Episode) -> None:
        actions = CATCH_ACTIONS if task == "catch" else GRID_ACTIONS
        base = f"{task}/{_slug(episode.label)}/seed{episode.seed}"
        for step, frame in enumerate(episode.frames):
            self.stream.set_time("step", sequence=step)
            self.stream.log(f"{base}/frame", rr.Image((np.asarray(frame) * 255).astype(np.uint8)))
        for step in range(len(episode.q_policy)):
            self.stream.set_time("step", sequence=step)
            for i, name in enumerate(actions):
                self.stream.log(f"{base}/q/policy/{name}", rr.Scalars(float(episode.q_policy[step][i])))
                self.stream.log(f"{base}/q/content/{name}", rr.Scalars(float(episode.q_content[step][i])))
            self.stream.log(f"{base}/l_content", rr.Scalars(episode.l_content[step]))
            if episode.l_style:
                self.stream.log(f"{base}/l_style", rr.Scalars(episode.l_style[step]))

    def heat_map(self, label: str, counts: np.ndarray, target: tuple[int, int]) -> None:
        self.stream.set_time("step", sequence=0)
        self.stream.log(f"grid/heatmap/{_slug(label)}", rr.Image(heat_image(counts, target)))

    def text(self, entity: str, body: str) -> None:
        self.stream.set_time("step", sequence=0)
        self.stream.log(entity, rr.TextDocument(body))

    def close(self) -> None:
        self.stream.flush()
