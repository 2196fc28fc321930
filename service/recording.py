"""Recording with Rerun: a file (and optionally a live viewer) per run, written off the control thread.

Rows are buffered and sent as columns once per flush interval, so a long run makes few chunks. A
long run is also split into segment files (``<name>.rrd``, ``<name>.part2.rrd``, ...) every
``rotate_after_s`` of simulated time; they share one recording id, so each file's footer index stays
bounded and the viewer still shows one recording. What to log is up to the daemon's mode: each mode's
``recording.py`` (``service/teleop``, ``service/paint``, ``service/iron``, with what paint and iron share in
``service/oet``) holds its schema, the entity paths and event kinds it writes and the summary that reads
them back (``npst review``, through :mod:`service.recording_reader`). Each marks the recording with its
mode (:meth:`Recorder.mark_mode`), so the review knows which summary applies without guessing.

An event is written under ``events/<kind>`` as a text line for the viewer and, beside it, its data map
as JSON in a column of its own (``EVENT_DATA``: one string column, so no field can change type between
events), so a summary reads facts, never the text meant for people.

Retention keeps a daemon that runs for days from filling its disk: at start and at each rotation the
oldest ``.rrd`` files of the recording directory go once their total or their age passes the limits,
never the segment being written. Below ``min_free_mb`` of free disk the daemon stops recording.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
import uuid
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("RERUN_ANALYTICS", "0")

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from service.config import RecordingConfig
from service.events import Event
from service.robots.base import LinkFrame, LinkGeometry

SIM_TIMELINE = "sim_time"
MODE_ENTITY = "meta/mode"  # static text: the mode that wrote the recording (teleop, paint, iron)
EVENTS_PREFIX = "events"
EVENT_DATA = "event_data"  # the column beside each event's TextLog: its data map as JSON
EVENT_LEVELS = {"error": "ERROR", "rejected": "WARN", "watchdog": "WARN", "clamped": "DEBUG"}


def event_entity(kind: str) -> str:
    return f"{EVENTS_PREFIX}/{kind}"


def encode_event_data(data: dict) -> str:
    return json.dumps(data, default=repr, sort_keys=True)


def segment_path(path: Path, index: int) -> Path:
    return path if index == 1 else path.with_name(f"{path.stem}.part{index}{path.suffix}")


def apply_retention(directory: Path, keep: Path | None, max_total_mb: float, max_age_h: float,
                    now: float | None = None) -> list[str]:
    """Delete the oldest ``*.rrd`` files in ``directory`` until they total at most ``max_total_mb`` and
    none is older than ``max_age_h`` (a limit of 0 is off); ``keep`` is never deleted. Returns notices."""
    now = time.time() if now is None else now
    files = []
    for path in Path(directory).glob("*.rrd"):
        try:
            stat = path.stat()
        except OSError:
            continue  # gone meanwhile
        files.append((stat.st_mtime, stat.st_size, path))
    files.sort()
    total = sum(size for _, size, _ in files)
    notices = []
    for mtime, size, path in files:
        if keep is not None and path.resolve() == Path(keep).resolve():
            continue
        too_old = max_age_h > 0 and now - mtime > max_age_h * 3600.0
        too_much = max_total_mb > 0 and total > max_total_mb * 2**20
        if not (too_old or too_much):
            continue
        try:
            path.unlink()
        except OSError as error:
            notices.append(f"retention could not delete {path}: {error}")
            continue
        total -= size
        why = f"older than {max_age_h:g} h" if too_old else f"recordings over {max_total_mb:g} MB"
        notices.append(f"retention deleted {path} ({size / 2**20:.1f} MB, {why})")
    return notices


def _z_to(direction: np.ndarray) -> list[float]:
    """Quaternion (x, y, z, w) rotating +z onto ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    d = direction / np.linalg.norm(direction)
    w = 1.0 + float(np.dot(z, d))
    if w < 1e-9:
        return [1.0, 0.0, 0.0, 0.0]
    quaternion = np.array([*np.cross(z, d), w])
    return (quaternion / np.linalg.norm(quaternion)).tolist()


class _ColumnBuffer:
    """Rows waiting to be sent as columns: one ``send_columns`` per entity per flush."""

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
    def __init__(self, config: RecordingConfig, path: Path | None, viewer_url: str | None,
                 blueprint: rrb.Blueprint, log_static: Callable[[Recorder], None]) -> None:
        self._config = config
        self.path = Path(path) if path is not None else None
        self._viewer_url = viewer_url
        self._blueprint = blueprint
        self._log_static = log_static
        self._recording_id = str(uuid.uuid4())
        self._stream: rr.RecordingStream | None = None
        self._segment = 0
        self._segment_started = 0.0
        self._last_flush = 0.0
        self.time = 0.0
        self._scalars = _ColumnBuffer()
        self._points = _ColumnBuffer()
        self._transforms = _ColumnBuffer()
        self.segments: list[Path] = []
        self._notices: list[str] = []
        self._next_disk_check = 0.0

    def start(self) -> None:
        self._open_segment(0.0)

    def take_notices(self) -> list[str]:
        notices, self._notices = self._notices, []
        return notices

    def disk_problem(self) -> str | None:
        """Why recording must stop now (the disk is nearly full), or None."""
        if self.path is None or self._config.min_free_mb <= 0 or time.monotonic() < self._next_disk_check:
            return None
        self._next_disk_check = time.monotonic() + 1.0  # statvfs is cheap, but not at 100 Hz
        free = shutil.disk_usage(self.path.parent).free / 2**20
        if free < self._config.min_free_mb:
            return f"disk nearly full: {free:.0f} MB free under {self.path.parent} (recording.min_free_mb " \
                   f"{self._config.min_free_mb:g})"
        return None

    def _open_segment(self, sim_time: float) -> None:
        """Start the next segment file on the same stream (a new stream per segment would leak)."""
        if self._stream is None:
            batcher = rr.ChunkBatcherConfig(flush_tick=self._config.flush_interval_s,
                                            flush_num_bytes=8 * 1024 * 1024, flush_num_rows=1 << 20)
            self._stream = rr.RecordingStream("npst-teleop", recording_id=self._recording_id, batcher_config=batcher)
        else:
            self._flush_columns()
            self._flush_stream()
        stream = self._stream
        self._segment += 1
        sinks: list[rr.FileSink | rr.GrpcSink] = []
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            target = segment_path(self.path, self._segment)
            sinks.append(rr.FileSink(str(target)))
            self.segments.append(target)
            self._notices += apply_retention(self.path.parent, target, self._config.max_total_mb,
                                             self._config.max_age_h)
        if self._viewer_url:
            sinks.append(rr.GrpcSink(self._viewer_url))
        stream.set_sinks(*sinks, default_blueprint=self._blueprint)
        self._segment_started = sim_time
        self.static("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP)
        self._log_static(self)

    @property
    def _live(self) -> rr.RecordingStream:
        if self._stream is None:
            raise RuntimeError("the recorder is not started, or already closed")
        return self._stream

    # --- time -----------------------------------------------------------------------------
    def at(self, sim_time: float) -> None:
        """Set the time of what follows; rotates segments and flushes buffered columns when due."""
        self.time = sim_time
        if sim_time - self._segment_started > self._config.rotate_after_s:
            self._open_segment(sim_time)
        elif sim_time - self._last_flush >= self._config.flush_interval_s:
            self._flush_columns()
            self._last_flush = sim_time

    # --- buffered rows (sent as columns) --------------------------------------------------
    def scalar(self, entity: str, value: float) -> None:
        self._scalars.add(entity, self.time, float(value))

    def point(self, entity: str, position) -> None:
        self._points.add(entity, self.time, position)

    def transform(self, entity: str, frame: LinkFrame) -> None:
        self._transforms.add(entity, self.time, (frame.position, frame.rotation))

    # --- immediate rows -------------------------------------------------------------------
    def log(self, entity: str, archetype) -> None:
        self._live.set_time(SIM_TIMELINE, duration=self.time)
        self._live.log(entity, archetype)

    def static(self, entity: str, archetype) -> None:
        self._live.log(entity, archetype, static=True)

    def mark_mode(self, mode: str) -> None:
        """Say which mode wrote this recording (call from the mode's static logging: every segment has it)."""
        self.static(MODE_ENTITY, rr.TextDocument(mode))

    def event(self, event: Event) -> None:
        self._live.set_time(SIM_TIMELINE, duration=self.time)
        self._live.set_time("wall_time", timestamp=event.wall_time)
        text = rr.TextLog(event.message, level=EVENT_LEVELS.get(event.kind, "INFO"))
        data = rr.AnyValues(event_data=encode_event_data(event.data))  # the column EVENT_DATA
        self._live.log(event_entity(event.kind), text, data)

    def link_shapes(self, prefix: str, geometry: list[LinkGeometry], colour=(230, 230, 235)) -> None:
        """Static capsules of a robot's links, each under ``<prefix>/<link>/shape``."""
        for link in geometry:
            start, end = np.asarray(link.start), np.asarray(link.end)
            length = float(np.linalg.norm(end - start))
            shape: rr.Ellipsoids3D | rr.Capsules3D
            if length < 1e-6:
                shape = rr.Ellipsoids3D(centers=[start], half_sizes=[[link.radius] * 3], colors=[colour])
            else:
                shape = rr.Capsules3D(lengths=[length], radii=[link.radius], translations=[start],
                                      quaternions=[_z_to(end - start)], colors=[colour])
            self.static(f"{prefix}/{link.name}/shape", shape)

    def _flush_columns(self) -> None:
        s = self._live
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

    def close(self) -> None:
        if self._stream is not None:
            self._finish_stream()
            self._stream = None

    def _finish_stream(self) -> None:
        self._flush_columns()
        self._flush_stream()
        self._live.disconnect()

    def _flush_stream(self) -> None:
        """Flush the sinks; a viewer that cannot be reached never holds up the file."""
        try:
            self._live.flush(timeout_sec=self._config.flush_timeout_s)
        except RuntimeError as error:
            print(f"npst recorder: {error}", file=sys.stderr)
