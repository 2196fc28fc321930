"""``npst review FILE``: read a recording back (all of its segments) and summarise the run.

The summary is the recording's mode's own (``service/<mode>/recording.py``, next to the writer, so the
entity paths and event kinds are spelled once); the mode is the one the recording was marked with. A
recording written before recordings were marked is taken for what its entities say.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from service.recording_reader import Recording, read_recording, segments

__all__ = ["Recording", "format_summary", "read_recording", "segments", "summarise", "summariser"]

SCHEMAS = {"teleop": "service.teleop.recording", "paint": "service.paint.recording", "iron": "service.iron.recording"}


def _legacy_mode(recording: Recording) -> str:
    from service.iron.recording import WRIST_FORCE  # noqa: PLC0415 - a schema loads only when asked for
    from service.paint.recording import PAINTED_PCT  # noqa: PLC0415

    if PAINTED_PCT in recording.series:
        return "paint"
    if WRIST_FORCE in recording.series:
        return "iron"
    return "teleop"


def summariser(mode: str):
    """The schema module of ``mode``: its ``summarise(recording)`` and ``format_summary(summary)``."""
    if mode not in SCHEMAS:
        raise ValueError(f"recording of an unknown mode {mode!r} (known: {', '.join(SCHEMAS)})")
    return importlib.import_module(SCHEMAS[mode])


def summarise(path: Path) -> dict:
    recording = read_recording(path)
    mode = recording.mode or _legacy_mode(recording)
    return {"path": str(path), "segments": len(segments(path)), **summariser(mode).summarise(recording)}


def format_summary(summary: dict) -> str:
    return summariser(summary.get("mode", "teleop")).format_summary(summary)
