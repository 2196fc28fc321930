"""Real-time pacing of a fixed-rate loop, and the one paced loop every mode runs in.

:class:`RealTimeClock` waits for each tick's deadline (asleep, or spinning) and keeps the health figures
the daemon reports (overruns, real-time factor). :class:`PacedLoop` ticks a mode with it until told to stop and gives all
modes the same failure path: a tick that raises faults the mode, and from then on the loop ticks the
mode's hold-on-fault step instead, so the robot is brought to rest and held there, never left where a
half-done tick put it, and the physics keeps running until the daemon exits.
"""

from __future__ import annotations

import os
import threading
import time
import traceback
from typing import Protocol


class RealTimeClock:
    """Waits until each tick's deadline; late ticks are counted, never skipped.

    ``spin``: wait busy instead of asleep, so the CPU stays awake and its caches keep the loop's working set
    (only for a loop with a CPU of its own: it holds that CPU all the time). The spin yields the CPU at every
    turn: under SCHED_FIFO a thread that never yields keeps every other thread of its priority on that CPU
    (the control process's link thread) from running at all.
    """

    def __init__(self, period: float, spin: bool = False) -> None:
        self.period = period
        self.spin = spin
        self.ticks = 0
        self.overruns = 0
        self.real_time_factor = 0.0
        self._start = time.monotonic()
        self._deadline = self._start

    def wait(self) -> None:
        """Block until the next tick is due (call once before each tick)."""
        now = time.monotonic()
        if now < self._deadline:
            if self.spin:
                while time.monotonic() < self._deadline:
                    os.sched_yield()
            else:
                time.sleep(self._deadline - now)
        elif now - self._deadline > self.period:
            self.overruns += 1
            if now - self._deadline > 0.1:  # far behind (machine stalled): resynchronise, don't sprint
                self._deadline = now
        self._deadline += self.period
        self.ticks += 1
        elapsed = time.monotonic() - self._start
        if elapsed > 0:
            self.real_time_factor = min(self.ticks * self.period / elapsed, 10.0)


class PacedMode(Protocol):
    """What :class:`PacedLoop` needs from a mode."""

    @property
    def faulted(self) -> bool:
        """True once :meth:`fault` was called (by the loop or by any other thread)."""

    def tick(self) -> None:
        """One control step in normal operation (may raise: the loop faults the mode)."""

    def hold_on_fault(self) -> None:
        """One control step once faulted: bring the robot to rest, or keep it there. An exception
        here is not caught: nothing is left to hold the robot with, so the loop ends with it and the
        daemon's supervisor reports it."""

    def fault(self, reason: str, detail: str = "") -> None:
        """Stop obeying commands and plans from now on (any thread; only the first call counts).
        ``detail`` is the traceback, for the error event."""


class PacedLoop:
    """Ticks a :class:`PacedMode` every ``period`` seconds of wall time until ``stop`` is set.

    ``overruns`` and ``real_time_factor`` are the clock's figures (read them from any thread). Usage::

        loop = PacedLoop(robot.timestep)
        loop.run(stop_event, mode)   # on the control thread; returns once stop_event is set
    """

    def __init__(self, period: float, spin: bool = False) -> None:
        self.period = period
        self.spin = spin
        self.clock = RealTimeClock(period, spin)  # replaced when ``run`` starts: figures of 0 until then

    @property
    def overruns(self) -> int:
        return self.clock.overruns

    @property
    def real_time_factor(self) -> float:
        return self.clock.real_time_factor

    def run(self, stop: threading.Event, mode: PacedMode) -> None:
        # The clock starts with the loop: the time a mode takes to get ready after building its loop
        # would otherwise count as an overrun and lower the real-time factor.
        self.clock = RealTimeClock(self.period, self.spin)
        while not stop.is_set():
            self.clock.wait()
            if mode.faulted:
                mode.hold_on_fault()
                continue
            try:
                mode.tick()
            except Exception as error:  # noqa: BLE001 - a bug in a tick must hold the robot, not end the thread
                mode.fault(f"control tick failed: {error!r}", traceback.format_exc(limit=8))
