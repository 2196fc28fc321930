"""Read a recording back, all of its segments: scalar series, events (with their data) and the mode.

What the entity paths mean is each mode's schema (``service/<mode>/recording.py``); this module only
turns the Rerun file into plain Python: a :class:`Recording`.
"""

from __future__ import annotations

import json
import os
import re
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

os.environ.setdefault("RERUN_ANALYTICS", "0")

import numpy as np
from rerun.chunk import RrdReader

from service.recording import EVENT_DATA, EVENTS_PREFIX, MODE_ENTITY, SIM_TIMELINE

SCALARS = "Scalars:scalars"
TEXT = "TextLog:text"
DOCUMENT = "TextDocument:text"


@dataclass
class Series:
    times: list[float] = field(default_factory=list)
    values: list = field(default_factory=list)

    def array(self) -> np.ndarray:
        order = np.argsort(self.times, kind="stable")
        return np.asarray(self.values, dtype=object if self.values and isinstance(self.values[0], str) else float)[order]


@dataclass(frozen=True)
class RecordedEvent:
    time: float  # simulated seconds
    message: str  # the text meant for people: shown, never parsed
    data: dict  # the event's data (empty in recordings written before events kept it)


@dataclass
class Recording:
    series: dict[str, Series]
    event_rows: dict[str, list[RecordedEvent]] = field(default_factory=dict)
    mode: str | None = None  # None: a recording written before recordings were marked with their mode

    def values(self, entity: str) -> np.ndarray:
        return self.series[entity].array() if entity in self.series else np.array([])

    def times(self, entity: str) -> np.ndarray:
        return np.sort(np.asarray(self.series[entity].times)) if entity in self.series else np.array([])

    def last(self, entity: str, default: float = 0.0) -> float:
        values = self.values(entity)
        return float(values[-1]) if len(values) else default

    def events(self, kind: str) -> list[RecordedEvent]:
        """The events of ``kind`` in time order."""
        return self.event_rows.get(kind, [])

    @property
    def duration_s(self) -> float:
        all_times = [t for s in self.series.values() for t in s.times]
        return (max(all_times) - min(all_times)) if all_times else 0.0

    @property
    def end_s(self) -> float:
        """The last sim time anything was recorded at (what a SIGKILL leaves readable)."""
        return max((t for s in self.series.values() for t in s.times), default=0.0)


def segments(path: Path) -> list[Path]:
    """The file and the segments a long run rotated into (``name.part2.rrd``, ...), in order.

    Recording retention deletes the oldest segments first, the first file included, so a run whose
    first file is gone is read from the segments that are left."""
    path = Path(path)
    pattern = re.compile(re.escape(path.stem) + r"\.part(\d+)" + re.escape(path.suffix) + "$")
    parts = sorted((int(m.group(1)), p) for p in path.parent.glob(f"{path.stem}.part*{path.suffix}")
                   if (m := pattern.match(p.name)))
    if parts and not path.exists():
        return [p for _, p in parts]
    return [path, *(p for _, p in parts)]


def _seconds(time_value) -> float:
    return time_value.total_seconds() if hasattr(time_value, "total_seconds") else time_value / 1e9


def _first(row):
    return row[0] if isinstance(row, list) else row


def read_recording(path: Path) -> Recording:
    """Every scalar series and event of a recording, by entity path, on the sim-time timeline (seconds)."""
    series: dict[str, Series] = defaultdict(Series)
    events: dict[str, list[RecordedEvent]] = defaultdict(list)
    mode = None
    for segment in segments(path):
        if not segment.exists():
            raise FileNotFoundError(f"recording {segment} does not exist")
        for chunk in RrdReader(segment).stream():
            batch = chunk.to_record_batch()
            names = batch.schema.names
            entity = chunk.entity_path.lstrip("/")
            if entity == MODE_ENTITY and DOCUMENT in names:
                mode = next((_first(r) for r in batch.column(DOCUMENT).to_pylist() if r), mode)
                continue
            if SIM_TIMELINE not in names:
                continue
            column = SCALARS if SCALARS in names else TEXT if TEXT in names else None
            if column is None:
                continue
            times = batch.column(SIM_TIMELINE).to_pylist()
            rows = batch.column(column).to_pylist()
            data = batch.column(EVENT_DATA).to_pylist() if EVENT_DATA in names else [None] * len(rows)
            target = series[entity]
            is_event = column == TEXT and entity.startswith(f"{EVENTS_PREFIX}/")
            for time_value, row, encoded in zip(times, rows, data):
                if time_value is None or row is None:
                    continue
                seconds, value = _seconds(time_value), _first(row)
                target.times.append(seconds)
                target.values.append(value)
                if is_event:
                    fields = json.loads(_first(encoded)) if encoded else {}
                    events[entity.removeprefix(f"{EVENTS_PREFIX}/")].append(RecordedEvent(seconds, str(value), fields))
    for rows in events.values():
        rows.sort(key=lambda event: event.time)
    return Recording(dict(series), dict(events), mode)


def stats(values, percentiles: tuple[int, ...]) -> dict[str, float]:
    """``{mean, p<n>..., max, count}`` of ``values`` ({} when there are none)."""
    if len(values) == 0:
        return {}
    values = np.asarray(values, dtype=float)
    result = {"mean": float(values.mean())}
    result.update({f"p{p}": float(np.percentile(values, p)) for p in percentiles})
    result["max"] = float(values.max())
    result["count"] = int(len(values))
    return result
