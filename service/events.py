"""Daemon events: what happened (status changes, rejections, faults), queued for the ``events`` topic and the recording."""

from __future__ import annotations

import queue
import time
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Event:
    kind: str  # status | rejected | watchdog | style | operator | info | error
    message: str
    data: dict = field(default_factory=dict)
    wall_time: float = field(default_factory=time.time)

    def to_message(self) -> dict:
        return {"kind": self.kind, "message": self.message, "data": self.data, "stamp": self.wall_time}


# Kinds a client's safety logic relies on: never dropped, whatever else floods the queue.
ESSENTIAL_KINDS = frozenset({"status", "watchdog", "error", "operator"})


class EventQueue:
    """Thread-safe, non-blocking queue of events; producers never wait. Past the cap, events are dropped
    (and counted) except the essential kinds, which the cap does not apply to."""

    def __init__(self, capacity: int = 10_000) -> None:
        self._queue: queue.SimpleQueue[Event] = queue.SimpleQueue()
        self._capacity = capacity
        self.dropped = 0

    def put(self, kind: str, message: str, **data: object) -> None:
        """An event that happens now (stamped with the wall time of this call)."""
        self.put_event(Event(kind, message, data))

    def put_event(self, event: Event) -> None:
        """An event as it was made, stamp included: one passed on from another process's queue."""
        if event.kind not in ESSENTIAL_KINDS and self._queue.qsize() >= self._capacity:
            self.dropped += 1
            return
        self._queue.put(event)

    def drain(self) -> list[Event]:
        events = []
        while True:
            try:
                events.append(self._queue.get_nowait())
            except queue.Empty:
                return events
