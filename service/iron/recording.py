"""What an iron run records: TEO, the iron and the board in 3D, the generalized goals in 3D, and as
time series each feature (x, y, z relative to the board, the wrist force) beside the goal OET works
towards, the raw wrist force, RIT and evaluations."""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from service.oet.recording import OetRecording
from service.recording import Recorder
from service.robots.base import LinkGeometry

FEATURES = ("x", "y", "z", "force")


class IronRecording(OetRecording):
    def __init__(self, geometry: list[LinkGeometry], goals: np.ndarray, force_scale: float, half_size, rate_hz: float):
        super().__init__(geometry, rate_hz)
        self._goals = np.asarray(goals, dtype=float)
        self._scale = np.array([1.0, 1.0, 1.0, force_scale])
        self._half = [float(half_size[0]), float(half_size[1]), 0.005]

    def blueprint(self) -> rrb.Blueprint:
        return self.layout("TEO and the board", [("Force [N]: perceived, goal, wrist", "/metrics/features/force"),
                                                 ("Position [m] vs generalized", "/metrics/features"),
                                                 ("RIT", "/metrics/rit")])

    def log_static(self, recorder: Recorder) -> None:
        super().log_static(recorder)
        recorder.static("world/goals", rr.Points3D(self._goals[:, :3], radii=0.008, colors=[(40, 180, 90)]))

    def record(self, recorder: Recorder, mode) -> None:
        if not self.due(mode):
            return
        recorder.at(mode.sim_seconds)
        self.record_robot(recorder, mode)
        top = mode.robot.board_top()
        recorder.log("world/board", rr.Boxes3D(centers=[top], half_sizes=[self._half], colors=[(120, 170, 120)],
                                              fill_mode="solid"))
        features = mode.task.features(mode.sensed()) * self._scale
        goal = mode.planner.goals[min(mode.planner.status.goal_index + 1, len(mode.planner.goals) - 1)] * self._scale
        for name, value, target in zip(FEATURES, features, goal):
            recorder.scalar(f"metrics/features/{name}/perceived", float(value))
            recorder.scalar(f"metrics/features/{name}/generalized", float(target))
        recorder.scalar("metrics/features/force/wrist", mode.robot.pressing_force())
        recorder.scalar("metrics/search/goal_index", mode.planner.status.goal_index)
        self.record_planner(recorder, mode.planner)
