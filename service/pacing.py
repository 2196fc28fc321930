"""Real-time pacing of a fixed-rate loop, with the health figures the daemon reports."""

from __future__ import annotations

import time


class RealTimeClock:
    """Sleeps until each tick's deadline; late ticks are counted, never skipped."""

    def __init__(self, period: float) -> None:
        self.period = period
        self.ticks = 0
        self.overruns = 0
        self.real_time_factor = 0.0
        self._start = time.monotonic()
        self._deadline = self._start

    def wait(self) -> None:
        """Block until the next tick is due (call once before each tick)."""
        now = time.monotonic()
        if now < self._deadline:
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
