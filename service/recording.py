"""Recording with Rerun: the robot in 3D, targets and trails, time series, events, a blueprint.

The recorder runs on the daemon's I/O thread, never on the control thread. A long run is split
into segment files (``<name>.rrd``, ``<name>.part2.rrd``, ...) that share one recording id, so each
file's footer index stays bounded and the viewer still shows one recording.
"""

from __future__ import annotations

import os
import time
import uuid
from collections import deque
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


def blueprint() -> rrb.Blueprint:
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(name="Robot", origin="/world"),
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
        self._operator_trail: deque = deque(maxlen=config.trail_length)
        self._ee_trail: deque = deque(maxlen=config.trail_length)
        self._last_log = -1.0
        self._last_style: tuple[str, float] | None = None
        self.segments: list[Path] = []

    def start(self) -> None:
        self._open_segment()

    def _open_segment(self) -> None:
        if self._stream is not None:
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
        stream.set_sinks(*sinks, default_blueprint=blueprint())
        self._stream = stream
        self._segment_started = time.monotonic()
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
        s.log("metrics/tracking/error_mm", rr.SeriesLines(names="operator target to end effector [mm]"), static=True)
        s.log("metrics/timing/latency_ms", rr.SeriesPoints(names="command to set-point [ms]", marker_sizes=1.5), static=True)

    def log_snapshot(self, snapshot: Snapshot, new_latencies: list[float]) -> None:
        if snapshot.sim_time - self._last_log < 1.0 / self._config.rate_hz:
            return
        self._last_log = snapshot.sim_time
        if time.monotonic() - self._segment_started > self._config.rotate_after_s:
            self._open_segment()
        s = self._stream
        s.set_time(SIM_TIMELINE, duration=snapshot.sim_time)
        s.set_time("wall_time", timestamp=snapshot.wall_time)
        for frame in snapshot.link_frames:
            s.log(f"world/robot/{frame.name}", rr.Transform3D(translation=frame.position, mat3x3=frame.rotation))
        operator, ee, setpoint = snapshot.operator_target, snapshot.ee_position, snapshot.setpoint
        self._operator_trail.append(operator)
        self._ee_trail.append(ee)
        s.log("world/operator/target", rr.Points3D([operator], radii=0.012, colors=[(255, 140, 0)]))
        s.log("world/operator/trail", rr.LineStrips3D([list(self._operator_trail)], radii=0.002, colors=[(255, 140, 0)]))
        s.log("world/ee/position", rr.Points3D([ee], radii=0.01, colors=[(40, 160, 255)]))
        s.log("world/ee/trail", rr.LineStrips3D([list(self._ee_trail)], radii=0.002, colors=[(40, 160, 255)]))
        s.log("world/setpoint", rr.Points3D([setpoint], radii=0.006, colors=[(80, 220, 80)]))
        s.log("world/policy_target", rr.Points3D([snapshot.policy_target], radii=0.006, colors=[(220, 60, 200)]))
        error_mm = 1000.0 * float(np.linalg.norm(np.subtract(operator, ee)))
        s.log("metrics/tracking/error_mm", rr.Scalars(error_mm))
        s.log("metrics/tracking/status", rr.Scalars(int(snapshot.status)))
        age = snapshot.command_age if np.isfinite(snapshot.command_age) else -1.0
        s.log("metrics/timing/command_age_ms", rr.Scalars(1000.0 * age))
        s.log("metrics/timing/tick_compute_us", rr.Scalars(snapshot.tick_compute_us))
        s.log("metrics/timing/real_time_factor", rr.Scalars(snapshot.real_time_factor))
        for latency in new_latencies:
            s.log("metrics/timing/latency_ms", rr.Scalars(1000.0 * latency))
        s.log("metrics/counters/accepted", rr.Scalars(snapshot.accepted))
        s.log("metrics/counters/rejected", rr.Scalars(snapshot.rejected))
        style = (snapshot.style, snapshot.strength)
        if style != self._last_style:
            s.log("metrics/style/strength", rr.Scalars(snapshot.strength))
            s.log("metrics/style/name", rr.TextDocument(snapshot.style))
            self._last_style = style

    def log_event(self, event: Event, sim_time: float) -> None:
        s = self._stream
        s.set_time(SIM_TIMELINE, duration=sim_time)
        s.set_time("wall_time", timestamp=event.wall_time)
        level = EVENT_LEVELS.get(event.kind, "INFO")
        s.log(f"events/{event.kind}", rr.TextLog(event.message, level=level))

    def log_policy_step(self, sim_time: float, losses: dict[str, float], content_mm: np.ndarray,
                        generated_mm: np.ndarray, compute_ms: float) -> None:
        s = self._stream
        s.set_time(SIM_TIMELINE, duration=sim_time)
        for name, value in losses.items():
            s.log(f"metrics/style/loss_{name}", rr.Scalars(float(value)))
        s.log("metrics/timing/policy_step_ms", rr.Scalars(compute_ms))
        s.log("policy/window/content", rr.LineStrips3D([np.asarray(content_mm) / 1000.0], colors=[(255, 140, 0)]))
        s.log("policy/window/generated", rr.LineStrips3D([np.asarray(generated_mm) / 1000.0], colors=[(220, 60, 200)]))

    def close(self) -> None:
        if self._stream is not None:
            self._stream.flush()
            self._stream.disconnect()
            self._stream = None
