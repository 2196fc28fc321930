"""The messages between the daemon and its control process, over a multiprocessing pipe.

The daemon sends :class:`StyleRequest`, :class:`FaultRequest` and :class:`Stop`. The control process
sends :class:`Ready` (or :class:`Failed`) once it has started, then, as they happen, :class:`Events`,
:class:`StyleChanged`, :class:`PolicyStepTaken` and :class:`FaultReported`, one :class:`StyleReply` per
request carrying the request's id, and :class:`Stopped` (or :class:`Failed`) when its loop ends.
Commands, snapshots, tick times and latencies do not go through the pipe: see ``control_slots``.
"""

from __future__ import annotations

from dataclasses import dataclass

from service.events import Event
from service.teleop.style_stage import PolicyStep, StyleState


# --- daemon -> control process ----------------------------------------------------------------
@dataclass(frozen=True)
class StyleRequest:
    request_id: int
    style: str | None
    strength: float | None


@dataclass(frozen=True)
class FaultRequest:
    """Another thread of the daemon failed: brake the arm to rest and obey no more commands."""

    reason: str


@dataclass(frozen=True)
class Stop:
    """End the loop and exit."""


# --- control process -> daemon ----------------------------------------------------------------
@dataclass(frozen=True)
class Ready:
    """The loop is built and the policies loaded; the stage's state to start from."""

    style: StyleState


@dataclass(frozen=True)
class Failed:
    """The control process could not start, or its loop ended with an error (the traceback)."""

    detail: str


@dataclass(frozen=True)
class Stopped:
    """The loop ended as asked."""


@dataclass(frozen=True)
class Events:
    events: list[Event]  # each with the wall time it happened at


@dataclass(frozen=True)
class StyleChanged:
    style: StyleState


@dataclass(frozen=True)
class PolicyStepTaken:
    step: PolicyStep | None
    steps: int  # policy steps taken so far


@dataclass(frozen=True)
class FaultReported:
    """The loop faulted, for this reason (its own, or the one the daemon asked with)."""

    reason: str


@dataclass(frozen=True)
class StyleReply:
    request_id: int
    error: str | None  # why the request was refused (nothing changed), or None
    style: StyleState


ToControl = StyleRequest | FaultRequest | Stop
FromControl = Ready | Failed | Stopped | Events | StyleChanged | PolicyStepTaken | FaultReported | StyleReply
