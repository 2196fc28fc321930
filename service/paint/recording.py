"""What a paint run records, and reads back: TEO and its tool in 3D, the wall by painter, progress,
RIT, evaluations (what every OET mode records is :mod:`service.oet.recording`)."""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from policies.cgda.paint import COLLABORATOR, ROBOT, PaintWall
from service.oet.recording import OetRecording, format_oet, oet_summary
from service.recording import Recorder
from service.recording_reader import Recording
from service.robots.base import LinkGeometry

MODE = "paint"

# --- entity paths ------------------------------------------------------------------------------
WALL = "world/wall"
PAINTED_PCT = "metrics/paint/painted_pct"
GENERALIZED_PCT = "metrics/paint/generalized_pct"  # the painted % the goal OET works towards expects
GOAL_INDEX = "metrics/paint/goal_index"

# --- event kinds -------------------------------------------------------------------------------
PAINT_EVENT = "paint"  # data: cell and painter (robot, collaborator), or reset: true (a fresh wall)
ROBOT_PAINTER, COLLABORATOR_PAINTER = "robot", "collaborator"

CELL_COLOURS = {0: (235, 235, 235), ROBOT: (40, 120, 255), COLLABORATOR: (255, 150, 30)}


class PaintRecording(OetRecording):
    mode = MODE

    def __init__(self, geometry: list[LinkGeometry], wall: PaintWall, rate_hz: float) -> None:
        super().__init__(geometry, rate_hz)
        self._wall = wall
        self._last_wall: bytes | None = None

    def blueprint(self) -> rrb.Blueprint:
        return self.layout("TEO and the wall", [("Painted % vs generalized action", "/metrics/paint"),
                                                ("RIT", "/metrics/rit"), ("Evaluations", "/metrics/search")])

    def log_static(self, recorder: Recorder) -> None:
        super().log_static(recorder)
        self._last_wall = None

    def record(self, recorder: Recorder, mode) -> None:
        if not self.due(mode):
            return
        recorder.at(mode.sim_seconds)
        self.record_robot(recorder, mode)
        state = mode.live.state
        if state.tobytes() != self._last_wall:
            self._last_wall = state.tobytes()
            config = self._wall.config
            recorder.log(WALL, rr.Boxes3D(
                centers=self._wall.centres, half_sizes=[[0.004, config.cell_width / 2 * 0.96, config.cell_height / 2 * 0.96]],
                colors=[CELL_COLOURS[int(v)] for v in state], fill_mode="solid"))
        planner = mode.planner
        status = planner.status
        goals = planner.goals
        recorder.scalar(PAINTED_PCT, mode.live.painted_percentage())
        recorder.scalar(GENERALIZED_PCT, float(np.ravel(goals[min(status.goal_index, len(goals) - 1)])[0]))
        recorder.scalar(GOAL_INDEX, status.goal_index)
        self.record_planner(recorder, planner)


def summarise(recording: Recording) -> dict:
    paints = recording.events(PAINT_EVENT)
    painted = recording.values(PAINTED_PCT)
    return {
        "mode": MODE,
        "duration_s": float(np.ptp(recording.times(PAINTED_PCT))) if len(painted) else 0.0,
        "painted_pct": float(painted[-1]) if len(painted) else 0.0,
        "cells_by_robot": sum(e.data.get("painter") == ROBOT_PAINTER for e in paints),
        "cells_by_collaborator": sum(e.data.get("painter") == COLLABORATOR_PAINTER for e in paints),
        "fresh_walls": sum(e.data.get("reset") is True for e in paints),
        **oet_summary(recording),
    }


def format_summary(summary: dict) -> str:
    return "\n".join([
        f"recording {summary['path']} (paint mode, {summary['segments']} segment(s))",
        f"  duration               {summary['duration_s']:.1f} s",
        f"  painted                {summary['painted_pct']:.1f} % ({summary['cells_by_robot']} cells by the robot, "
        f"{summary['cells_by_collaborator']} by the collaborator, {summary['fresh_walls']} fresh walls)",
        *format_oet(summary),
    ])
