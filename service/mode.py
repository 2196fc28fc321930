"""What the daemon runs: one mode per task (teleoperation of the Panda, TEO's collaborative paint)."""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod

import rerun.blueprint as rrb

from service.bus import Bus
from service.events import EventQueue
from service.recording import Recorder


class DaemonMode(ABC):
    """A task the daemon serves: its bus declarations, its control thread, its state and its recording."""

    events: EventQueue

    @abstractmethod
    def declare(self, bus: Bus) -> None:
        """Declare the mode's subscribers and queryables (callbacks only store and signal)."""

    def start(self) -> None:  # noqa: B027 - an optional hook
        """Start helpers (worker processes, planner threads) before the control thread runs."""

    @abstractmethod
    def run(self, stop: threading.Event) -> None:
        """The control thread: tick in real time until ``stop`` is set."""

    def stop(self) -> None:  # noqa: B027 - an optional hook
        """Stop the helpers; the control thread has already ended."""

    @property
    @abstractmethod
    def sim_time(self) -> float: ...

    @abstractmethod
    def state_message(self) -> dict:
        """The ``state`` message published at the state rate."""

    @abstractmethod
    def blueprint(self) -> rrb.Blueprint: ...

    @abstractmethod
    def log_static(self, recorder: Recorder) -> None: ...

    @abstractmethod
    def record(self, recorder: Recorder) -> None:
        """Log what changed since the last call (runs on the I/O thread)."""

    @abstractmethod
    def summary(self) -> str:
        """One line printed when the daemon stops."""
