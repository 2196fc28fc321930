"""What a paint run records: TEO and its tool in 3D, the wall by painter, progress, RIT, evaluations."""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from policies.cgda.paint import COLLABORATOR, ROBOT, PaintWall
from service.recording import Recorder
from service.robots.base import LinkGeometry

CELL_COLOURS = {0: (235, 235, 235), ROBOT: (40, 120, 255), COLLABORATOR: (255, 150, 30)}


class PaintRecording:
    def __init__(self, geometry: list[LinkGeometry], wall: PaintWall, rate_hz: float) -> None:
        self._geometry = geometry
        self._wall = wall
        self._period = 1.0 / rate_hz
        self._last = -1.0
        self._last_wall: bytes | None = None
        self._planned_logged = 0
        self._moved_logged = 0

    def blueprint(self) -> rrb.Blueprint:
        return rrb.Blueprint(
            rrb.Horizontal(
                rrb.Spatial3DView(name="TEO and the wall", origin="/world"),
                rrb.Vertical(
                    rrb.TimeSeriesView(name="Painted % vs generalized action", origin="/metrics/paint"),
                    rrb.TimeSeriesView(name="RIT", origin="/metrics/rit"),
                    rrb.TimeSeriesView(name="Evaluations", origin="/metrics/search"),
                    rrb.TextLogView(name="Events", origin="/events"),
                ),
                column_shares=[3, 2],
            ),
            collapse_panels=True,
        )

    def log_static(self, recorder: Recorder) -> None:
        recorder.link_shapes("world/robot", self._geometry)
        recorder.static("world/tool", rr.Points3D.from_fields(radii=0.02, colors=[(200, 30, 30)]))
        self._last_wall = None

    def record(self, recorder: Recorder, mode) -> None:
        t = mode.sim_seconds
        if t - self._last < self._period:
            return
        self._last = t
        recorder.at(t)
        for frame in mode.robot.link_frames():
            recorder.transform(f"world/robot/{frame.name}", frame)
        recorder.point("world/tool", mode.robot.tool_position())
        state = mode.live.state
        if state.tobytes() != self._last_wall:
            self._last_wall = state.tobytes()
            config = self._wall.config
            recorder.log("world/wall", rr.Boxes3D(
                centers=self._wall.centres, half_sizes=[[0.004, config.cell_width / 2 * 0.96, config.cell_height / 2 * 0.96]],
                colors=[CELL_COLOURS[int(v)] for v in state], fill_mode="solid"))
        planner = mode.planner
        status = planner.status
        goals = planner.goals
        recorder.scalar("metrics/paint/painted_pct", mode.live.painted_percentage())
        recorder.scalar("metrics/paint/generalized_pct", float(np.ravel(goals[min(status.goal_index, len(goals) - 1)])[0]))
        recorder.scalar("metrics/paint/goal_index", status.goal_index)
        history = planner.history
        if len(history) < self._planned_logged:  # a fresh wall restarted the planner
            self._planned_logged = self._moved_logged = 0
        for step in history[self._planned_logged:]:
            recorder.scalar("metrics/rit/planning_s", step.planning_s)
            recorder.scalar("metrics/search/evaluations", status.evaluations)
        self._planned_logged = len(history)
        for step in history[self._moved_logged:]:
            if step.motion_s is None:
                break
            recorder.scalar("metrics/rit/motion_s", step.motion_s)
            recorder.scalar("metrics/rit/rit_s", step.rit_s)
            self._moved_logged += 1
