"""Where the teleop mode's 1 kHz loop runs: in a control process of its own, or on a thread of the daemon.

Both give the mode the same handle (:class:`TeleopControl`): its snapshot, its status, fault and
rest, style requests, tick and latency figures. ``control.isolation`` picks one.
"""

from __future__ import annotations

import multiprocessing
import threading
from typing import Protocol

from service.config import DaemonConfig
from service.events import EventQueue
from service.robots.base import LinkGeometry
from service.teleop.control_slots import RingLatencies, RingTickStatistics
from service.teleop.inbox import CommandInbox
from service.teleop.loop import build_panda_loop
from service.teleop.shared_slots import SharedRing
from service.teleop.state import Snapshot, Status
from service.teleop.style_stage import PolicyStep, StyleState


class StyleControl(Protocol):
    """The policy stage as the mode sees it (the stage itself, or its proxy in the daemon's process)."""

    latest_step: PolicyStep | None
    steps: int

    @property
    def state(self) -> StyleState: ...

    def request(self, style: str | None = None, strength: float | None = None) -> StyleState: ...


LATENCY_RING = 20_000  # latencies kept for the recorder (which takes them at 50 Hz): 20 s of a 1 kHz stream


class TeleopControl(Protocol):
    link_geometry: list[LinkGeometry]
    tick_times: RingTickStatistics
    """Compute time of every tick, seconds (the last ``control.tick_stats_window``)."""
    latencies: RingLatencies
    """Command stamp to the tick that used it, seconds, for every accepted command."""

    @property
    def stage(self) -> StyleControl: ...

    def start(self) -> None:
        """Build what runs the loop and load the style policies; ready to ``run`` when it returns."""

    def run(self, stop: threading.Event) -> None:
        """The daemon's control thread: until ``stop``; raises if the loop can no longer run."""

    def stop(self) -> None: ...

    def inbox_changed(self) -> None:
        """The inbox took a command or changed a counter (called on the thread that changed it)."""

    def fault(self, reason: str) -> None: ...

    @property
    def faulted(self) -> bool: ...

    @property
    def fault_reason(self) -> str | None: ...

    @property
    def at_rest(self) -> bool: ...

    @property
    def status(self) -> Status: ...

    def snapshot(self) -> Snapshot: ...


class InProcessControl:
    """The loop on the daemon's control thread, reading the inbox directly (``isolation: thread``)."""

    def __init__(self, config: DaemonConfig, inbox: CommandInbox, events: EventQueue) -> None:
        self.loop = build_panda_loop(config, events, inbox)
        context = multiprocessing.get_context("spawn")  # the same rings as a control process's, in this process
        self.tick_times = RingTickStatistics(SharedRing(context, config.control.tick_stats_window))
        self.latencies = RingLatencies(SharedRing(context, LATENCY_RING), SharedRing(context, LATENCY_RING))
        self.loop.statistics, self.loop.latencies = self.tick_times, self.latencies
        self.stage = self.loop.stage
        self.link_geometry = self.loop.robot.link_geometry()

    def start(self) -> None:
        self.loop.stage.start(lambda: self.loop.latest_snapshot)

    def run(self, stop: threading.Event) -> None:
        self.loop.run(stop)

    def stop(self) -> None:
        self.loop.stage.stop()

    def inbox_changed(self) -> None:
        """Nothing to do: the loop reads the inbox itself."""

    def fault(self, reason: str) -> None:
        self.loop.fault(reason)

    @property
    def faulted(self) -> bool:
        return self.loop.faulted

    @property
    def fault_reason(self) -> str | None:
        return self.loop.fault_reason

    @property
    def at_rest(self) -> bool:
        return self.loop.at_rest

    @property
    def status(self) -> Status:
        return self.loop.status

    def snapshot(self) -> Snapshot:
        return self.loop.latest_snapshot


def make_control(config: DaemonConfig, inbox: CommandInbox, events: EventQueue) -> TeleopControl:
    if config.control.isolation == "thread":
        return InProcessControl(config, inbox, events)
    from service.teleop.control_process import ControlProcess  # noqa: PLC0415 - only this isolation needs it

    return ControlProcess(config, inbox, events)
