"""What a paint run records: TEO and its tool in 3D, the wall by painter, progress, RIT, evaluations."""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from policies.cgda.paint import COLLABORATOR, ROBOT, PaintWall
from service.oet.recording import OetRecording
from service.recording import Recorder
from service.robots.base import LinkGeometry

CELL_COLOURS = {0: (235, 235, 235), ROBOT: (40, 120, 255), COLLABORATOR: (255, 150, 30)}


class PaintRecording(OetRecording):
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
            recorder.log("world/wall", rr.Boxes3D(
                centers=self._wall.centres, half_sizes=[[0.004, config.cell_width / 2 * 0.96, config.cell_height / 2 * 0.96]],
                colors=[CELL_COLOURS[int(v)] for v in state], fill_mode="solid"))
        planner = mode.planner
        status = planner.status
        goals = planner.goals
        recorder.scalar("metrics/paint/painted_pct", mode.live.painted_percentage())
        recorder.scalar("metrics/paint/generalized_pct", float(np.ravel(goals[min(status.goal_index, len(goals) - 1)])[0]))
        recorder.scalar("metrics/paint/goal_index", status.goal_index)
        self.record_planner(recorder, planner)
