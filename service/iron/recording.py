"""What an iron run records, and reads back: TEO, the iron and the board in 3D, the generalized goals in
3D, and as time series each feature (x, y, z relative to the board, the wrist force) beside the goal OET
works towards, the raw wrist force, RIT and evaluations (what every OET mode records is
:mod:`service.oet.recording`)."""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from service.oet.recording import OetRecording, format_oet, oet_summary
from service.recording import Recorder
from service.recording_reader import Recording
from service.robots.base import LinkGeometry

MODE = "iron"
FEATURES = ("x", "y", "z", "force")

# --- entity paths ------------------------------------------------------------------------------
BOARD = "world/board"
GOALS = "world/goals"
WRIST_FORCE = "metrics/features/force/wrist"  # N, the raw sensor (the force feature is its mean)
GOAL_INDEX = "metrics/search/goal_index"


def perceived(feature: str) -> str:
    return f"metrics/features/{feature}/perceived"


def generalized(feature: str) -> str:
    """The feature's value at the goal OET works towards."""
    return f"metrics/features/{feature}/generalized"


# --- event kinds -------------------------------------------------------------------------------
DISTURBANCE_EVENT = "disturbance"  # data: board (the board's new top, m) or push (the force, N)


class IronRecording(OetRecording):
    mode = MODE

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
        recorder.static(GOALS, rr.Points3D(self._goals[:, :3], radii=0.008, colors=[(40, 180, 90)]))

    def record(self, recorder: Recorder, mode) -> None:
        if not self.due(mode):
            return
        recorder.at(mode.sim_seconds)
        self.record_robot(recorder, mode)
        top = mode.robot.board_top()
        recorder.log(BOARD, rr.Boxes3D(centers=[top], half_sizes=[self._half], colors=[(120, 170, 120)],
                                       fill_mode="solid"))
        features = mode.task.features(mode.sensed()) * self._scale
        goal = mode.planner.goals[min(mode.planner.status.goal_index + 1, len(mode.planner.goals) - 1)] * self._scale
        for name, value, target in zip(FEATURES, features, goal):
            recorder.scalar(perceived(name), float(value))
            recorder.scalar(generalized(name), float(target))
        recorder.scalar(WRIST_FORCE, mode.robot.pressing_force())
        recorder.scalar(GOAL_INDEX, mode.planner.status.goal_index)
        self.record_planner(recorder, mode.planner)


def summarise(recording: Recording) -> dict:
    wrist = recording.values(WRIST_FORCE)
    disturbances = recording.events(DISTURBANCE_EVENT)
    final = {name: (recording.last(perceived(name)), recording.last(generalized(name))) for name in FEATURES}
    return {
        "mode": MODE,
        "duration_s": float(np.ptp(recording.times(WRIST_FORCE))) if len(wrist) else 0.0,
        "peak_wrist_force_n": float(wrist.max()) if len(wrist) else 0.0,
        "final_features": {name: {"perceived": p, "goal": g} for name, (p, g) in final.items()},
        "board_moves": sum("board" in e.data for e in disturbances),
        "pushes": sum("push" in e.data for e in disturbances),
        **oet_summary(recording),
    }


def format_summary(summary: dict) -> str:
    final = summary["final_features"]
    return "\n".join([
        f"recording {summary['path']} (iron mode, {summary['segments']} segment(s))",
        f"  duration               {summary['duration_s']:.1f} s",
        f"  peak wrist force       {summary['peak_wrist_force_n']:.1f} N",
        "  last features          " + ", ".join(f"{name} {v['perceived']:.3f} (goal {v['goal']:.3f})"
                                                for name, v in final.items()),
        f"  disturbances           {summary['board_moves']} board moves, {summary['pushes']} pushes",
        *format_oet(summary),
    ])
