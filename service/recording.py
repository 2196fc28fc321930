"""Recording with Rerun: the robot in 3D, targets and trails, time series, events, a blueprint.

The recorder runs on the daemon's I/O thread, never on the control thread. A long run is split
into segment files (``<name>.rrd``, ``<name>.part2.rrd``, ...) every ``rotate_after_s`` of simulated
time; they share one recording id, so each file's footer index stays bounded and the viewer still
shows one recording.
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path

os.environ.setdefault("RERUN_ANALYTICS", "0")

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from service.config import RecordingConfig, Workspace
from service.robots.base import LinkGeometry
from service.state import Event, Snapshot

SIM_TIMELINE = "sim_time"
EVENT_LEVELS = {"error": "ERROR", "rejected": "WARN", "watchdog": "WARN", "clamped": "DEBUG"}


POINT_STYLES = {  # entity: (radius m, colour)
    "world/operator/target": (0.012, (255, 140, 0)),
    "world/ee/position": (0.01, (40, 160, 255)),
    "world/setpoint": (0.006, (80, 220, 80)),
    "world/policy_target": (0.006, (220, 60, 200)),
}


def blueprint(trail_seconds: float) -> rrb.Blueprint:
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


def segment_path(path: Path, index: int) -> Path:
    return path if index == 1 else path.with_name(f"{path.stem}.part{index}{path.suffix}")


def _z_to(direction: np.ndarray) -> list[float]:
    """Quaternion (x, y, z, w) rotating +z onto ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    d = direction / np.linalg.norm(direction)
    axis = np.cross(z, d)
    w = 1.0 + float(np.dot(z, d))
    if w < 1e-9:
        return [1.0, 0.0, 0.0, 0.0]
    quaternion = np.array([*axis, w])
    return (quaternion / np.linalg.norm(quaternion)).tolist()


class _ColumnBuffer:
    """Rows waiting to be sent as columns: one ``send_columns`` per entity per flush, few chunks."""

    def __init__(self) -> None:
        self.times: dict[str, list[float]] = {}
        self.rows: dict[str, list] = {}

    def add(self, entity: str, time_s: float, row) -> None:
        self.times.setdefault(entity, []).append(time_s)
        self.rows.setdefault(entity, []).append(row)

    def drain(self):
        for entity, times in self.times.items():
            yield entity, times, self.rows[entity]
        self.times, self.rows = {}, {}


class Recorder:
    def __init__(self, config: RecordingConfig, path: Path | None, viewer_url: str | None, robot: str,
                 geometry: list[LinkGeometry], workspace: Workspace) -> None:
        self._config = config
        self.path = Path(path) if path is not None else None
        self._viewer_url = viewer_url
        self._robot = robot
        self._geometry = geometry
        self._workspace = workspace
        self._recording_id = str(uuid.uuid4())
        self._stream: rr.RecordingStream | None = None
        self._segment = 0
        self._segment_started = 0.0
        self._last_log = -1.0
        self._last_flush = 0.0
        self._last_style: tuple[str, float] | None = None
        self._scalars = _ColumnBuffer()
        self._points = _ColumnBuffer()
        self._transforms = _ColumnBuffer()
        self.segments: list[Path] = []

    def start(self) -> None:
        self._open_segment()

    def _open_segment(self, sim_time: float = 0.0) -> None:
        if self._stream is not None:
            self._flush_columns()
            self._stream.flush()
            self._stream.disconnect()
        self._segment += 1
        batcher = rr.ChunkBatcherConfig(flush_tick=self._config.flush_interval_s,
                                        flush_num_bytes=8 * 1024 * 1024, flush_num_rows=1 << 20)
        stream = rr.RecordingStream("npst-teleop", recording_id=self._recording_id, batcher_config=batcher)
        sinks = []
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            target = segment_path(self.path, self._segment)
            sinks.append(rr.FileSink(str(target)))
            self.segments.append(target)
        if self._viewer_url:
            sinks.append(rr.GrpcSink(self._viewer_url))
        stream.set_sinks(*sinks, default_blueprint=blueprint(self._config.trail_seconds))
        self._stream = stream
        self._segment_started = sim_time
        self._log_static()

    def _log_static(self) -> None:
        s = self._stream
        s.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        low, high = np.asarray(self._workspace.min), np.asarray(self._workspace.max)
        s.log("world/workspace", rr.Boxes3D(centers=[(low + high) / 2], half_sizes=[(high - low) / 2],
                                            colors=[(120, 120, 120, 80)]), static=True)
        for link in self._geometry:
            start, end = np.asarray(link.start), np.asarray(link.end)
            length = float(np.linalg.norm(end - start))
            if length < 1e-6:
                shape = rr.Ellipsoids3D(centers=[start], half_sizes=[[link.radius] * 3], colors=[(230, 230, 235)])
            else:
                shape = rr.Capsules3D(lengths=[length], radii=[link.radius], translations=[start],
                                      quaternions=[_z_to(end - start)], colors=[(230, 230, 235)])
            s.log(f"world/robot/{link.name}/shape", shape, static=True)
        for entity, (radius, colour) in POINT_STYLES.items():
            s.log(entity, rr.Points3D.from_fields(radii=radius, colors=[colour]), static=True)
        s.log("metrics/tracking/error_mm", rr.SeriesLines(names="operator target to end effector [mm]"), static=True)
        s.log("metrics/timing/latency_ms", rr.SeriesPoints(names="command to set-point [ms]", marker_sizes=1.5),
              static=True)

    def log_snapshot(self, snapshot: Snapshot, new_latencies: list[float]) -> None:
        """Buffer one snapshot (at most ``rate_hz``); buffers go out as columns every flush interval."""
        t = snapshot.sim_time
        if t - self._last_log < 1.0 / self._config.rate_hz:
            return
        self._last_log = t
        if t - self._segment_started > self._config.rotate_after_s:
            self._open_segment(t)
        for frame in snapshot.link_frames:
            self._transforms.add(f"world/robot/{frame.name}", t, (frame.position, frame.rotation))
        operator, ee = snapshot.operator_target, snapshot.ee_position
        for entity, position in (("world/operator/target", operator), ("world/ee/position", ee),
                                 ("world/setpoint", snapshot.setpoint), ("world/policy_target", snapshot.policy_target)):
            self._points.add(entity, t, position)
        age = snapshot.command_age if np.isfinite(snapshot.command_age) else -1.0
        for entity, value in (
            ("metrics/tracking/error_mm", 1000.0 * float(np.linalg.norm(np.subtract(operator, ee)))),
            ("metrics/tracking/status", int(snapshot.status)),
            ("metrics/timing/command_age_ms", 1000.0 * age),
            ("metrics/timing/tick_compute_us", snapshot.tick_compute_us),
            ("metrics/timing/real_time_factor", snapshot.real_time_factor),
            ("metrics/counters/accepted", snapshot.accepted),
            ("metrics/counters/rejected", snapshot.rejected),
        ):
            self._scalars.add(entity, t, value)
        for latency in new_latencies:
            self._scalars.add("metrics/timing/latency_ms", t, 1000.0 * latency)
        style = (snapshot.style, snapshot.strength)
        if style != self._last_style:
            self._scalars.add("metrics/style/strength", t, snapshot.strength)
            self._last_style = style
        if t - self._last_flush >= self._config.flush_interval_s:
            self._flush_columns()
            self._last_flush = t

    def _flush_columns(self) -> None:
        s = self._stream
        for entity, times, values in self._scalars.drain():
            s.send_columns(entity, indexes=[rr.TimeColumn(SIM_TIMELINE, duration=times)],
                           columns=rr.Scalars.columns(scalars=values))
        for entity, times, positions in self._points.drain():
            s.send_columns(entity, indexes=[rr.TimeColumn(SIM_TIMELINE, duration=times)],
                           columns=rr.Points3D.columns(positions=positions).partition([1] * len(positions)))
        for entity, times, frames in self._transforms.drain():
            translations = np.array([f[0] for f in frames])
            rotations = np.array([np.asarray(f[1]).reshape(9) for f in frames])
            s.send_columns(entity, indexes=[rr.TimeColumn(SIM_TIMELINE, duration=times)],
                           columns=rr.Transform3D.columns(translation=translations, mat3x3=rotations))

    def log_event(self, event: Event, sim_time: float) -> None:
        s = self._stream
        s.set_time(SIM_TIMELINE, duration=sim_time)
        s.set_time("wall_time", timestamp=event.wall_time)
        level = EVENT_LEVELS.get(event.kind, "INFO")
        s.log(f"events/{event.kind}", rr.TextLog(event.message, level=level))

    def log_policy_step(self, sim_time: float, losses: dict[str, float], content_mm: np.ndarray,
                        generated_mm: np.ndarray, compute_ms: float) -> None:
        for name, value in losses.items():
            self._scalars.add(f"metrics/style/loss_{name}", sim_time, float(value))
        self._scalars.add("metrics/timing/policy_step_ms", sim_time, compute_ms)
        s = self._stream
        s.set_time(SIM_TIMELINE, duration=sim_time)
        s.log("policy/window/content", rr.LineStrips3D([np.asarray(content_mm) / 1000.0], colors=[(255, 140, 0)]))
        s.log("policy/window/generated", rr.LineStrips3D([np.asarray(generated_mm) / 1000.0], colors=[(220, 60, 200)]))

    def close(self) -> None:
        if self._stream is not None:
            self._flush_columns()
            self._stream.flush()
            self._stream.disconnect()
            self._stream = None
