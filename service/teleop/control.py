"""Where the teleop mode's 1 kHz loop runs: in a control process of its own, or on a thread of the daemon.

Both give the mode the same handle (:class:`TeleopControl`): its snapshot, its status, fault and
rest, style requests, tick and latency figures. ``control.isolation`` picks one.
"""

from __future__ import annotations

import threading
from typing import Protocol

from service.config import DaemonConfig
from service.events import EventQueue
from service.robots.base import LinkGeometry
from service.teleop.inbox import CommandInbox
from service.teleop.loop import LatencyLog, TickStatistics, build_panda_loop
from service.teleop.state import Snapshot, Status
from service.teleop.style_stage import PolicyStep, StyleState


class StyleControl(Protocol):
    """The policy stage as the mode sees it (the stage itself, or its proxy in the daemon's process)."""

    latest_step: PolicyStep | None
    steps: int

    @property
    def state(self) -> StyleState: ...

    def request(self, style: str | None = None, strength: float | None = None) -> StyleState: ...


class TeleopControl(Protocol):
    stage: StyleControl
    link_geometry: list[LinkGeometry]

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

    def tick_summary_us(self) -> dict[str, float]: ...

    def latencies_since(self, count: int) -> tuple[list[float], int]: ...


class InProcessControl:
    """The loop on the daemon's control thread, reading the inbox directly (``isolation: thread``)."""

    def __init__(self, config: DaemonConfig, inbox: CommandInbox, events: EventQueue) -> None:
        self.loop = build_panda_loop(config, events, inbox)
        self._tick_times = TickStatistics(config.control.tick_stats_window)
        self._latencies = LatencyLog()
        self.loop.statistics, self.loop.latencies = self._tick_times, self._latencies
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
        return self.loop.status == Status.FAULT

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

    def tick_summary_us(self) -> dict[str, float]:
        return self._tick_times.summary_us()

    def latencies_since(self, count: int) -> tuple[list[float], int]:
        return self._latencies.since(count)


def make_control(config: DaemonConfig, inbox: CommandInbox, events: EventQueue) -> TeleopControl:
    if config.control.isolation == "thread":
        return InProcessControl(config, inbox, events)
    from service.teleop.control_process import ControlProcess  # noqa: PLC0415 - only this isolation needs it

    return ControlProcess(config, inbox, events)
