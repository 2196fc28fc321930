"""What every OET mode records: TEO and its tool in 3D, and per waypoint the planning, motion and
RIT times and the evaluations; a mode's recording adds its task (the wall, the board and the force)."""

from __future__ import annotations

import rerun as rr
import rerun.blueprint as rrb

from service.recording import Recorder
from service.robots.base import LinkGeometry


class OetRecording:
    def __init__(self, geometry: list[LinkGeometry], rate_hz: float) -> None:
        self._geometry = geometry
        self._period = 1.0 / rate_hz
        self._last = -1.0
        self._planned_logged = 0
        self._moved_logged = 0

    @staticmethod
    def layout(scene: str, series: list[tuple[str, str]]) -> rrb.Blueprint:
        """TEO and the task in 3D beside the ``(name, origin)`` time series and the events."""
        return rrb.Blueprint(
            rrb.Horizontal(
                rrb.Spatial3DView(name=scene, origin="/world"),
                rrb.Vertical(*(rrb.TimeSeriesView(name=name, origin=origin) for name, origin in series),
                             rrb.TextLogView(name="Events", origin="/events")),
                column_shares=[3, 2],
            ),
            collapse_panels=True,
        )

    def log_static(self, recorder: Recorder) -> None:
        recorder.link_shapes("world/robot", self._geometry)
        recorder.static("world/tool", rr.Points3D.from_fields(radii=0.02, colors=[(200, 30, 30)]))

    def due(self, mode) -> bool:
        """True (and the recorder's time set) when a new sample is due at the recording rate."""
        if mode.sim_seconds - self._last < self._period:
            return False
        self._last = mode.sim_seconds
        return True

    def record_robot(self, recorder: Recorder, mode) -> None:
        for frame in mode.robot.link_frames():
            recorder.transform(f"world/robot/{frame.name}", frame)
        recorder.point("world/tool", mode.robot.tool_position())

    def record_planner(self, recorder: Recorder, planner) -> None:
        history = planner.history
        if len(history) < self._planned_logged:  # the planner was restarted
            self._planned_logged = self._moved_logged = 0
        for step in history[self._planned_logged:]:
            recorder.scalar("metrics/rit/planning_s", step.planning_s)
            recorder.scalar("metrics/search/evaluations", planner.status.evaluations)
        self._planned_logged = len(history)
        for step in history[self._moved_logged:]:
            if step.motion_s is None:
                break
            recorder.scalar("metrics/rit/motion_s", step.motion_s)
            recorder.scalar("metrics/rit/rit_s", step.rit_s)
            self._moved_logged += 1
