"""What every OET mode records, and reads back: TEO and its tool in 3D, the status code, and per waypoint
the planning, motion and RIT times and the evaluations. A mode's recording adds its task (the wall, the
board and the force) and its summary adds to :func:`oet_summary`.

The entity paths and event kinds here are the only place they are spelled: the modes log with these
names and the summaries read them back.
"""

from __future__ import annotations

import rerun as rr
import rerun.blueprint as rrb

from service.oet.state import Status
from service.recording import Recorder
from service.recording_reader import Recording, stats
from service.robots.base import LinkGeometry

# --- entity paths ------------------------------------------------------------------------------
ROBOT = "world/robot"
TOOL = "world/tool"
STATUS = "metrics/status/code"  # Status, sampled at the recording rate
PLANNING_S = "metrics/rit/planning_s"  # one row per waypoint planned
MOTION_S = "metrics/rit/motion_s"  # one row per waypoint executed
RIT_S = "metrics/rit/rit_s"
EVALUATIONS = "metrics/search/evaluations"  # mental executions so far, at each waypoint planned

# --- event kinds (``events/<kind>``) -----------------------------------------------------------
STATUS_EVENT = "status"  # data: previous, status, code (Status), and reason at done and fault
ERROR_EVENT = "error"  # data: detail (the traceback) and code at a fault
REJECTED_EVENT = "rejected"  # data: reason
INFO_EVENT = "info"


class OetRecording:
    mode = "oet"  # the mode marker a subclass writes (paint, iron)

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
        recorder.mark_mode(self.mode)
        recorder.link_shapes(ROBOT, self._geometry)
        recorder.static(TOOL, rr.Points3D.from_fields(radii=0.02, colors=[(200, 30, 30)]))

    def due(self, mode) -> bool:
        """True (and the recorder's time set) when a new sample is due at the recording rate."""
        if mode.sim_seconds - self._last < self._period:
            return False
        self._last = mode.sim_seconds
        return True

    def record_robot(self, recorder: Recorder, mode) -> None:
        for frame in mode.robot.link_frames():
            recorder.transform(f"{ROBOT}/{frame.name}", frame)
        recorder.point(TOOL, mode.robot.tool_position())
        recorder.scalar(STATUS, int(mode.status))

    def record_planner(self, recorder: Recorder, planner) -> None:
        history = planner.history
        if len(history) < self._planned_logged:  # the planner was restarted
            self._planned_logged = self._moved_logged = 0
        for step in history[self._planned_logged:]:
            recorder.scalar(PLANNING_S, step.planning_s)
            recorder.scalar(EVALUATIONS, planner.status.evaluations)
        self._planned_logged = len(history)
        for step in history[self._moved_logged:]:
            if step.motion_s is None:
                break
            recorder.scalar(MOTION_S, step.motion_s)
            recorder.scalar(RIT_S, step.rit_s)
            self._moved_logged += 1


# --- reading back ------------------------------------------------------------------------------
def oet_summary(recording: Recording) -> dict:
    """What every OET run reports: the search, the times per waypoint, how the action ended, faults."""
    rejected: dict[str, int] = {}
    for event in recording.events(REJECTED_EVENT):
        reason = str(event.data.get("reason", "unknown"))
        rejected[reason] = rejected.get(reason, 0) + 1
    statuses = recording.events(STATUS_EVENT)
    return {
        "waypoints": len(recording.values(PLANNING_S)),
        "evaluations": int(recording.last(EVALUATIONS)),
        "planning_ms": stats(1000.0 * recording.values(PLANNING_S), (50, 95)),
        "motion_s": stats(recording.values(MOTION_S), (50,)),
        "finished": [e.message for e in statuses if e.data.get("code") == int(Status.DONE)],
        "faults": [str(e.data.get("reason", e.message)) for e in statuses if e.data.get("code") == int(Status.FAULT)],
        "rejected_by_reason": rejected,
    }


def format_oet(summary: dict) -> list[str]:
    planning, motion = summary["planning_ms"], summary["motion_s"]
    rejected = summary["rejected_by_reason"]
    return [
        f"  waypoints              {summary['waypoints']}, {summary['evaluations']} evaluations",
        "  planning per waypoint  " + (f"median {planning['p50']:.1f} ms, p95 {planning['p95']:.1f} ms, "
                                        f"max {planning['max']:.1f} ms" if planning else "no samples"),
        "  motion per waypoint    " + (f"mean {motion['mean']:.2f} s" if motion else "no samples"),
        "  rejected messages      " + (", ".join(f"{n} {reason}" for reason, n in sorted(rejected.items())) or "none"),
        *(f"  {text}" for text in summary["finished"]),
        *(f"  FAULT: {reason}" for reason in summary["faults"]),
    ]
