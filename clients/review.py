"""Read a recording back (all of its segments) and summarise the run."""

from __future__ import annotations

import os
import re
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

os.environ.setdefault("RERUN_ANALYTICS", "0")

import numpy as np
from rerun.chunk import RrdReader

from service.teleop.state import Status

TIMELINE = "sim_time"
TRACKING_STATUS = int(Status.TRACKING)


@dataclass
class Series:
    times: list[float] = field(default_factory=list)
    values: list = field(default_factory=list)

    def array(self) -> np.ndarray:
        order = np.argsort(self.times, kind="stable")
        return np.asarray(self.values, dtype=object if self.values and isinstance(self.values[0], str) else float)[order]


@dataclass
class Recording:
    series: dict[str, Series]

    def values(self, entity: str) -> np.ndarray:
        return self.series[entity].array() if entity in self.series else np.array([])

    def times(self, entity: str) -> np.ndarray:
        return np.sort(np.asarray(self.series[entity].times)) if entity in self.series else np.array([])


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


def read_recording(path: Path) -> Recording:
    """Every scalar and text row of a recording, by entity path, on the sim-time timeline (seconds)."""
    series: dict[str, Series] = defaultdict(Series)
    for segment in segments(path):
        if not segment.exists():
            raise FileNotFoundError(f"recording {segment} does not exist")
        for chunk in RrdReader(segment).stream():
            batch = chunk.to_record_batch()
            names = batch.schema.names
            if TIMELINE not in names:
                continue
            column = "Scalars:scalars" if "Scalars:scalars" in names else "TextLog:text" if "TextLog:text" in names else None
            if column is None:
                continue
            times = batch.column(TIMELINE).to_pylist()
            rows = batch.column(column).to_pylist()
            target = series[chunk.entity_path.lstrip("/")]
            for time_value, row in zip(times, rows):
                if time_value is None or row is None:
                    continue
                seconds = time_value.total_seconds() if hasattr(time_value, "total_seconds") else time_value / 1e9
                value = row[0] if isinstance(row, list) else row
                target.times.append(seconds)
                target.values.append(value)
    return Recording(dict(series))


def summarise(path: Path) -> dict:
    recording = read_recording(path)
    if "metrics/paint/painted_pct" in recording.series:
        return _paint_summary(path, recording)
    all_times = [t for s in recording.series.values() for t in s.times]
    error = recording.values("metrics/tracking/error_mm")
    status = recording.values("metrics/tracking/status")
    if len(status) == len(error) and len(error):
        error = error[status == TRACKING_STATUS]
    latency = recording.values("metrics/timing/latency_ms")
    tick = recording.values("metrics/timing/tick_compute_us")
    accepted = recording.values("metrics/counters/accepted")
    rejected = recording.values("metrics/counters/rejected")
    rejected_reasons: dict[str, int] = defaultdict(int)
    for text in recording.values("events/rejected"):
        rejected_reasons[str(text).split(":")[0]] += 1
    return {
        "tracking_error_by_style_mm": _by_style(recording),
        "path": str(path),
        "segments": len(segments(path)),
        "duration_s": (max(all_times) - min(all_times)) if all_times else 0.0,
        "accepted": int(accepted[-1]) if len(accepted) else 0,
        "rejected": int(rejected[-1]) if len(rejected) else 0,
        "style_switches": [str(t) for t in recording.values("events/style")],
        "watchdog_trips": len(recording.values("events/watchdog")),
        "status_changes": len(recording.values("events/status")),
        "tracking_error_mm": _stats(error, (50, 95)),
        "latency_ms": _stats(latency, (50, 95, 99)),
        "tick_compute_us": _stats(tick, (50, 99)),
        "policy_steps": len(recording.values("metrics/timing/policy_step_ms")),
    }


def _paint_summary(path: Path, recording: Recording) -> dict:
    painted = recording.values("metrics/paint/painted_pct")
    paints = [str(text) for text in recording.values("events/paint")]
    return {
        "path": str(path),
        "segments": len(segments(path)),
        "mode": "paint",
        "duration_s": float(np.ptp(recording.times("metrics/paint/painted_pct"))) if len(painted) else 0.0,
        "painted_pct": float(painted[-1]) if len(painted) else 0.0,
        "cells_by_robot": sum(text.startswith("robot painted") for text in paints),
        "cells_by_collaborator": sum(text.startswith("collaborator painted") for text in paints),
        "fresh_walls": sum(text == "fresh wall" for text in paints),
        "evaluations": int(recording.values("metrics/search/evaluations")[-1]) if "metrics/search/evaluations" in recording.series else 0,
        "planning_ms": _stats(1000.0 * recording.values("metrics/rit/planning_s"), (50, 95)),
        "motion_s": _stats(recording.values("metrics/rit/motion_s"), (50,)),
        "finished": [str(t) for t in recording.values("events/status") if "paint finished" in str(t)],
    }


def _format_paint(summary: dict) -> str:
    planning, motion = summary["planning_ms"], summary["motion_s"]
    return "\n".join([
        f"recording {summary['path']} (paint mode, {summary['segments']} segment(s))",
        f"  duration               {summary['duration_s']:.1f} s",
        f"  painted                {summary['painted_pct']:.1f} % ({summary['cells_by_robot']} cells by the robot, "
        f"{summary['cells_by_collaborator']} by the collaborator, {summary['fresh_walls']} fresh walls)",
        f"  evaluations            {summary['evaluations']}",
        "  planning per waypoint  " + (f"median {planning['p50']:.1f} ms, p95 {planning['p95']:.1f} ms, "
                                        f"max {planning['max']:.1f} ms" if planning else "no samples"),
        "  motion per waypoint    " + (f"mean {motion['mean']:.2f} s" if motion else "no samples"),
        *(f"  {text}" for text in summary["finished"]),
    ])


def _by_style(recording: Recording) -> dict[str, dict[str, float]]:
    """Operator-to-end-effector distance while tracking, split by the style (and strength) in force."""
    switches = list(zip(recording.times("events/style"), recording.values("events/style")))
    times = recording.times("metrics/tracking/error_mm")
    error = recording.values("metrics/tracking/error_mm")
    status = recording.values("metrics/tracking/status")
    if not switches or len(status) != len(error):
        return {}
    labels = np.full(len(times), "before the first switch", dtype=object)
    for (start, text), end in zip(switches, [t for t, _ in switches[1:]] + [np.inf]):
        label = str(text).removeprefix("style ")
        labels[(times >= start) & (times < end)] = label
    tracking = status == TRACKING_STATUS
    return {label: _stats(error[tracking & (labels == label)], (95,))
            for label in dict.fromkeys(labels[tracking])}


def _stats(values: np.ndarray, percentiles: tuple[int, ...]) -> dict[str, float]:
    if len(values) == 0:
        return {}
    values = np.asarray(values, dtype=float)
    stats = {"mean": float(values.mean())}
    stats.update({f"p{p}": float(np.percentile(values, p)) for p in percentiles})
    stats["max"] = float(values.max())
    stats["count"] = int(len(values))
    return stats


def format_summary(summary: dict) -> str:
    if summary.get("mode") == "paint":
        return _format_paint(summary)
    def line(name: str, stats: dict, unit: str) -> str:
        if not stats:
            return f"  {name:<22} no samples"
        parts = " ".join(f"{k} {v:.2f}" for k, v in stats.items() if k != "count")
        return f"  {name:<22} {parts} {unit} ({stats['count']} samples)"

    lines = [
        f"recording {summary['path']} ({summary['segments']} segment{'s' if summary['segments'] > 1 else ''})",
        f"  duration               {summary['duration_s']:.1f} s",
        f"  commands               {summary['accepted']} accepted, {summary['rejected']} rejected",
        f"  watchdog trips         {summary['watchdog_trips']}",
        f"  style switches         {len(summary['style_switches'])}"
        + "".join(f"\n    - {s}" for s in summary["style_switches"]),
        f"  policy steps           {summary['policy_steps']}",
        line("tracking error", summary["tracking_error_mm"], "mm"),
        *(line(f"  {label}", stats, "mm") for label, stats in summary["tracking_error_by_style_mm"].items()),
        line("command latency", summary["latency_ms"], "ms"),
        line("tick compute", summary["tick_compute_us"], "us"),
    ]
    return "\n".join(lines)
