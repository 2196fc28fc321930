"""The Rerun recording of ``npst bench npst --record FILE.rrd`` (Figures 22 and 23).

Entities, one timeline ``step`` per episode:

- ``<task>/<row>/seed<N>/frame``: the game's frames (Figure 22's catch-ball frames);
- ``<task>/<row>/seed<N>/q/content/<action>`` and ``.../q/policy/<action>``: the Q-values of Content
  and of the acting policy (Generated for the NPST rows) at each step;
- ``<task>/<row>/seed<N>/l_content`` and ``.../l_style``: the two losses per step;
- ``grid/heatmap/<row>``: visit counts over the runs (Figure 23), as a colour image, 16 x 16, the
  target outlined;
- ``<task>/table``: the printed table as a text document;
- with ``--draw``, TEO drawing grid paths on its wall (world frame, metres): ``grid/teo/board`` the
  board's cell borders, ``grid/teo/<row>/intended`` the line through the intended cell centres,
  ``grid/teo/<row>/tool`` the brush tip's whole trajectory and ``.../drawn`` the part on the wall,
  ``grid/teo/<row>/brush`` the tip against the timeline ``teo_time`` (simulated seconds), and
  ``grid/teo/<row>/cells`` the intended and the measured cells as text.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from policies.npst.algorithm8 import Episode
from policies.npst.games import CATCH_ACTIONS, GRID_ACTIONS

if TYPE_CHECKING:
    from policies.npst.teo_drawing import Drawing, TeoBoard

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

    def teo_drawing(self, label: str, board: TeoBoard, drawing: Drawing, timestep: float,
                    every_s: float = 0.02) -> None:
        """TEO's drawing of ``label``'s path: the board, the intended line, the brush's trajectory
        (``timestep`` seconds between its points; the timeline ``teo_time`` gets one every ``every_s``)."""
        base = f"grid/teo/{_slug(label)}"
        self.stream.set_time("step", sequence=0)
        self.stream.log("grid/teo/board", rr.LineStrips3D(board.grid_lines(), colors=[(160, 160, 160)], radii=0.0005))
        centres = np.array([board.point(cell) for cell in drawing.intended])
        self.stream.log(f"{base}/intended", rr.LineStrips3D([centres], colors=[(255, 64, 64)], radii=0.002))
        self.stream.log(f"{base}/tool", rr.LineStrips3D([drawing.tool_points], colors=[(120, 120, 255)], radii=0.001))
        self.stream.log(f"{base}/drawn", rr.Points3D(drawing.tool_points[drawing.touching], colors=[(20, 20, 20)],
                                                     radii=0.003))
        self.stream.log(f"{base}/cells", rr.TextDocument(
            f"intended: {drawing.intended}\nmeasured: {drawing.measured}\n"
            f"max centre error {drawing.max_centre_error * 1000:.1f} mm, max path deviation "
            f"{drawing.max_path_deviation * 1000:.1f} mm, {drawing.simulated_s:.2f} s simulated"))
        stride = max(1, int(round(every_s / timestep)))
        for index in range(0, len(drawing.tool_points), stride):
            self.stream.set_time("teo_time", duration=index * timestep)
            self.stream.log(f"{base}/brush", rr.Points3D(drawing.tool_points[index:index + 1], radii=0.006,
                                                         colors=[(20, 20, 20) if drawing.touching[index]
                                                                 else (120, 120, 255)]))
        self.stream.disable_timeline("teo_time")  # the later entities are on ``step`` only

    def text(self, entity: str, body: str) -> None:
        self.stream.set_time("step", sequence=0)
        self.stream.log(entity, rr.TextDocument(body))

    def close(self) -> None:
        self.stream.flush()
        self.stream.disconnect()  # writes the file's footer now, not when the stream is collected
