"""What a teleoperation run records, and reads back: the arm in 3D, targets and trails, tracking,
timing, style.

The entity paths here are the only place they are spelled: the writer logs them and :func:`summarise`
reads them back. The event kinds are the ones the control loop and the inbox emit (the policy stage's
style switches are its own ``STYLE_EVENT``).
"""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from service.config import Workspace
from service.recording import SIM_TIMELINE, Recorder
from service.recording_reader import Recording, stats
from service.robots.base import LinkGeometry
from service.teleop.state import Snapshot, Status
from service.teleop.style_stage import STYLE_EVENT, PolicyStep

MODE = "teleop"

# --- entity paths ------------------------------------------------------------------------------
WORKSPACE = "world/workspace"
ROBOT = "world/robot"
OPERATOR_TARGET = "world/operator/target"
EE_POSITION = "world/ee/position"
SETPOINT = "world/setpoint"
POLICY_TARGET = "world/policy_target"
TRACKING_ERROR_MM = "metrics/tracking/error_mm"  # operator target to end effector
TRACKING_STATUS = "metrics/tracking/status"  # Status, sampled with the error
LATENCY_MS = "metrics/timing/latency_ms"  # one row per command used
COMMAND_AGE_MS = "metrics/timing/command_age_ms"  # -1 before the first command
TICK_COMPUTE_US = "metrics/timing/tick_compute_us"
REAL_TIME_FACTOR = "metrics/timing/real_time_factor"
POLICY_STEP_MS = "metrics/timing/policy_step_ms"  # one row per style policy step
ACCEPTED = "metrics/counters/accepted"
REJECTED = "metrics/counters/rejected"
STYLE_STRENGTH = "metrics/style/strength"
STYLE_REST_FACTOR = "metrics/style/rest_factor"  # one row per policy step: 1 whole, 0 faded out at rest
POLICY_WINDOW_CONTENT = "policy/window/content"
POLICY_WINDOW_GENERATED = "policy/window/generated"


def style_loss(name: str) -> str:
    return f"metrics/style/loss_{name}"


# --- event kinds -------------------------------------------------------------------------------
STATUS_EVENT = "status"  # data: previous, status, code (Status)
WATCHDOG_EVENT = "watchdog"  # data: age
# STYLE_EVENT: the policy stage's (service.teleop.style_stage), which emits it
REJECTED_EVENT = "rejected"  # data: reason, and count when coalesced

POINT_STYLES = {  # entity: (radius m, colour)
    OPERATOR_TARGET: (0.012, (255, 140, 0)),
    EE_POSITION: (0.01, (40, 160, 255)),
    SETPOINT: (0.006, (80, 220, 80)),
    POLICY_TARGET: (0.006, (220, 60, 200)),
}


def teleop_blueprint(trail_seconds: float) -> rrb.Blueprint:
    trail = rrb.VisibleTimeRange(SIM_TIMELINE, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-trail_seconds),
                                 end=rrb.TimeRangeBoundary.cursor_relative())
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(name="Robot", origin="/world"),
                rrb.Spatial3DView(name=f"Trails (last {trail_seconds:g} s)", origin="/world",
                                  contents=["/world/operator/**", "/world/ee/**", "/world/setpoint", "/world/workspace"],
                                  time_ranges=trail),
                row_shares=[3, 2],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(name="Tracking", origin="/metrics/tracking"),
                rrb.TimeSeriesView(name="Timing", origin="/metrics/timing"),
                rrb.TimeSeriesView(name="Style", origin="/metrics/style"),
                rrb.TextLogView(name="Events", origin="/events"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


class TeleopRecording:
    """Feeds a :class:`Recorder` from control-loop snapshots and policy steps (on the I/O thread)."""

    def __init__(self, geometry: list[LinkGeometry], workspace: Workspace, rate_hz: float) -> None:
        self._geometry = geometry
        self._workspace = workspace
        self._period = 1.0 / rate_hz
        self._last = -1.0
        self._last_style: tuple[str, float] | None = None

    def log_static(self, recorder: Recorder) -> None:
        recorder.mark_mode(MODE)
        low, high = np.asarray(self._workspace.min), np.asarray(self._workspace.max)
        recorder.static(WORKSPACE, rr.Boxes3D(centers=[(low + high) / 2], half_sizes=[(high - low) / 2],
                                              colors=[(120, 120, 120, 80)]))
        recorder.link_shapes(ROBOT, self._geometry)
        for entity, (radius, colour) in POINT_STYLES.items():
            recorder.static(entity, rr.Points3D.from_fields(radii=radius, colors=[colour]))
        recorder.static(TRACKING_ERROR_MM, rr.SeriesLines(names="operator target to end effector [mm]"))
        recorder.static(LATENCY_MS, rr.SeriesPoints(names="command to set-point [ms]", marker_sizes=1.5))

    def snapshot(self, recorder: Recorder, snapshot: Snapshot, new_latencies: list[float]) -> None:
        """Record every new latency, and the snapshot itself at most ``rate_hz`` times per simulated second."""
        recorder.at(snapshot.sim_time)
        for latency in new_latencies:
            recorder.scalar(LATENCY_MS, 1000.0 * latency)
        if snapshot.sim_time - self._last < self._period:
            return
        self._last = snapshot.sim_time
        for frame in snapshot.link_frames:
            recorder.transform(f"{ROBOT}/{frame.name}", frame)
        operator, ee = snapshot.operator_target, snapshot.ee_position
        recorder.point(OPERATOR_TARGET, operator)
        recorder.point(EE_POSITION, ee)
        recorder.point(SETPOINT, snapshot.setpoint)
        recorder.point(POLICY_TARGET, snapshot.policy_target)
        age = snapshot.command_age if np.isfinite(snapshot.command_age) else -1.0
        recorder.scalar(TRACKING_ERROR_MM, 1000.0 * float(np.linalg.norm(np.subtract(operator, ee))))
        recorder.scalar(TRACKING_STATUS, int(snapshot.status))
        recorder.scalar(COMMAND_AGE_MS, 1000.0 * age)
        recorder.scalar(TICK_COMPUTE_US, snapshot.tick_compute_us)
        recorder.scalar(REAL_TIME_FACTOR, snapshot.real_time_factor)
        recorder.scalar(ACCEPTED, snapshot.accepted)
        recorder.scalar(REJECTED, snapshot.rejected)
        style = (snapshot.style, snapshot.strength)
        if style != self._last_style:
            recorder.scalar(STYLE_STRENGTH, snapshot.strength)
            self._last_style = style

    def policy_step(self, recorder: Recorder, step: PolicyStep) -> None:
        recorder.at(max(step.sim_time, recorder.time))
        for name, value in step.losses.items():
            recorder.scalar(style_loss(name), value)
        recorder.scalar(POLICY_STEP_MS, step.compute_ms)
        recorder.scalar(STYLE_REST_FACTOR, step.rest_factor)
        recorder.log(POLICY_WINDOW_CONTENT, rr.LineStrips3D([np.asarray(step.content_window) / 1000.0],
                                                            colors=[(255, 140, 0)]))
        recorder.log(POLICY_WINDOW_GENERATED, rr.LineStrips3D([np.asarray(step.generated_window) / 1000.0],
                                                              colors=[(220, 60, 200)]))


# --- reading back ------------------------------------------------------------------------------
def summarise(recording: Recording) -> dict:
    error = recording.values(TRACKING_ERROR_MM)
    status = recording.values(TRACKING_STATUS)
    if len(status) == len(error) and len(error):
        error = error[status == int(Status.TRACKING)]
    rejected_by_reason: dict[str, int] = {}
    for event in recording.events(REJECTED_EVENT):
        reason = str(event.data.get("reason", "unknown"))
        rejected_by_reason[reason] = rejected_by_reason.get(reason, 0) + int(event.data.get("count", 1))
    return {
        "mode": MODE,
        "tracking_error_by_style_mm": _by_style(recording),
        "duration_s": recording.duration_s,
        "end_s": recording.end_s,
        "accepted": int(recording.last(ACCEPTED)),
        "rejected": int(recording.last(REJECTED)),
        "rejected_by_reason": rejected_by_reason,
        "style_switches": [e.message for e in recording.events(STYLE_EVENT)],
        "watchdog_trips": len(recording.events(WATCHDOG_EVENT)),
        "status_changes": len(recording.events(STATUS_EVENT)),
        "faults": sum(e.data.get("code") == int(Status.FAULT) for e in recording.events(STATUS_EVENT)),
        "tracking_error_mm": stats(error, (50, 95)),
        "latency_ms": stats(recording.values(LATENCY_MS), (50, 95, 99)),
        "tick_compute_us": stats(recording.values(TICK_COMPUTE_US), (50, 99)),
        "policy_steps": len(recording.values(POLICY_STEP_MS)),
    }


def _style_label(data: dict, message: str) -> str:
    if "style" in data and "strength" in data:
        return f"{data['style']} at strength {float(data['strength']):.2f}"
    return message  # a style event without its data (an older recording): shown as it was written


def _by_style(recording: Recording) -> dict[str, dict[str, float]]:
    """Operator-to-end-effector distance while tracking, split by the style (and strength) in force."""
    switches = recording.events(STYLE_EVENT)
    times = recording.times(TRACKING_ERROR_MM)
    error = recording.values(TRACKING_ERROR_MM)
    status = recording.values(TRACKING_STATUS)
    if not switches or len(status) != len(error):
        return {}
    labels = np.full(len(times), "before the first switch", dtype=object)
    for switch, end in zip(switches, [e.time for e in switches[1:]] + [np.inf]):
        labels[(times >= switch.time) & (times < end)] = _style_label(switch.data, switch.message)
    tracking = status == int(Status.TRACKING)
    return {label: stats(error[tracking & (labels == label)], (95,)) for label in dict.fromkeys(labels[tracking])}


def format_summary(summary: dict) -> str:
    def line(name: str, values: dict, unit: str) -> str:
        if not values:
            return f"  {name:<22} no samples"
        parts = " ".join(f"{k} {v:.2f}" for k, v in values.items() if k != "count")
        return f"  {name:<22} {parts} {unit} ({values['count']} samples)"

    rejected = summary.get("rejected_by_reason", {})
    return "\n".join([
        f"recording {summary['path']} ({summary['segments']} segment{'s' if summary['segments'] > 1 else ''})",
        f"  duration               {summary['duration_s']:.1f} s",
        f"  commands               {summary['accepted']} accepted, {summary['rejected']} rejected"
        + (" (" + ", ".join(f"{n} {r}" for r, n in sorted(rejected.items())) + ")" if rejected else ""),
        f"  watchdog trips         {summary['watchdog_trips']}",
        f"  style switches         {len(summary['style_switches'])}"
        + "".join(f"\n    - {s}" for s in summary["style_switches"]),
        f"  policy steps           {summary['policy_steps']}",
        line("tracking error", summary["tracking_error_mm"], "mm"),
        *(line(f"  {label}", values, "mm") for label, values in summary["tracking_error_by_style_mm"].items()),
        line("command latency", summary["latency_ms"], "ms"),
        line("tick compute", summary["tick_compute_us"], "us"),
    ])
