"""What a teleoperation run records: the arm in 3D, targets and trails, tracking, timing, style."""

from __future__ import annotations

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from service.config import Workspace
from service.recording import SIM_TIMELINE, Recorder
from service.robots.base import LinkGeometry
from service.teleop.state import Snapshot
from service.teleop.style_stage import PolicyStep

POINT_STYLES = {  # entity: (radius m, colour)
    "world/operator/target": (0.012, (255, 140, 0)),
    "world/ee/position": (0.01, (40, 160, 255)),
    "world/setpoint": (0.006, (80, 220, 80)),
    "world/policy_target": (0.006, (220, 60, 200)),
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
        low, high = np.asarray(self._workspace.min), np.asarray(self._workspace.max)
        recorder.static("world/workspace", rr.Boxes3D(centers=[(low + high) / 2], half_sizes=[(high - low) / 2],
                                                      colors=[(120, 120, 120, 80)]))
        recorder.link_shapes("world/robot", self._geometry)
        for entity, (radius, colour) in POINT_STYLES.items():
            recorder.static(entity, rr.Points3D.from_fields(radii=radius, colors=[colour]))
        recorder.static("metrics/tracking/error_mm", rr.SeriesLines(names="operator target to end effector [mm]"))
        recorder.static("metrics/timing/latency_ms", rr.SeriesPoints(names="command to set-point [ms]", marker_sizes=1.5))

    def snapshot(self, recorder: Recorder, snapshot: Snapshot, new_latencies: list[float]) -> None:
        """Record every new latency, and the snapshot itself at most ``rate_hz`` times per simulated second."""
        recorder.at(snapshot.sim_time)
        for latency in new_latencies:
            recorder.scalar("metrics/timing/latency_ms", 1000.0 * latency)
        if snapshot.sim_time - self._last < self._period:
            return
        self._last = snapshot.sim_time
        for frame in snapshot.link_frames:
            recorder.transform(f"world/robot/{frame.name}", frame)
        operator, ee = snapshot.operator_target, snapshot.ee_position
        recorder.point("world/operator/target", operator)
        recorder.point("world/ee/position", ee)
        recorder.point("world/setpoint", snapshot.setpoint)
        recorder.point("world/policy_target", snapshot.policy_target)
        age = snapshot.command_age if np.isfinite(snapshot.command_age) else -1.0
        recorder.scalar("metrics/tracking/error_mm", 1000.0 * float(np.linalg.norm(np.subtract(operator, ee))))
        recorder.scalar("metrics/tracking/status", int(snapshot.status))
        recorder.scalar("metrics/timing/command_age_ms", 1000.0 * age)
        recorder.scalar("metrics/timing/tick_compute_us", snapshot.tick_compute_us)
        recorder.scalar("metrics/timing/real_time_factor", snapshot.real_time_factor)
        recorder.scalar("metrics/counters/accepted", snapshot.accepted)
        recorder.scalar("metrics/counters/rejected", snapshot.rejected)
        style = (snapshot.style, snapshot.strength)
        if style != self._last_style:
            recorder.scalar("metrics/style/strength", snapshot.strength)
            self._last_style = style

    def policy_step(self, recorder: Recorder, step: PolicyStep) -> None:
        recorder.at(max(step.sim_time, recorder.time))
        for name, value in step.losses.items():
            recorder.scalar(f"metrics/style/loss_{name}", value)
        recorder.scalar("metrics/timing/policy_step_ms", step.compute_ms)
        recorder.log("policy/window/content", rr.LineStrips3D([np.asarray(step.content_window) / 1000.0],
                                                              colors=[(255, 140, 0)]))
        recorder.log("policy/window/generated", rr.LineStrips3D([np.asarray(step.generated_window) / 1000.0],
                                                                colors=[(220, 60, 200)]))
