"""The daemon: one Zenoh bus, one mode (teleop or paint), a control thread, an I/O thread, a recorder.

Threads: ``control`` ticks the mode's physics in real time; ``io`` publishes state and events and
feeds the recorder; Zenoh's own threads only hand data over. Style inference and planning run in the
mode's own worker process or thread. The teleop mode runs its 1 kHz loop in a control process of its
own by default (``control.isolation``): its ``control`` thread here then passes on what that process
sends, and fails if the process dies.

Both threads are supervised: an exception (or a control fault) brakes the arm to rest, publishes an
error event, withdraws ``alive``, and the daemon exits non-zero. A failing recorder (disk full, a
write error) only stops the recording, with an error event: control goes on.
"""

from __future__ import annotations

import itertools
import logging
import os
import signal
import socket
import sys
import threading
import time
from datetime import UTC, datetime
from pathlib import Path

from service.bus import Bus
from service.config import DaemonConfig
from service.mode import DaemonMode
from service.recording import Recorder

# The control thread must get the interpreter back quickly when it wakes for its next tick.
GIL_SWITCH_INTERVAL_S = 0.0002

log = logging.getLogger(__name__)


def default_recording_path(directory: str, robot: str) -> Path:
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    return Path(directory) / f"{stamp}-{robot}.rrd"


class DuplicateDaemon(RuntimeError):
    """Another daemon already serves this robot name on the network."""


def make_mode(config: DaemonConfig) -> DaemonMode:
    if config.mode == "iron":
        from service.iron.mode import IronMode  # noqa: PLC0415 - a mode's modules load only when it runs

        return IronMode(config)
    if config.mode == "paint":
        from service.paint.mode import PaintMode  # noqa: PLC0415 - a mode's modules load only when it runs

        return PaintMode(config)
    from service.teleop.mode import TeleopMode  # noqa: PLC0415 - a mode's modules load only when it runs

    return TeleopMode(config)


class StopOnSignal:
    """Signal handler: the first signal sets ``stop`` (a clean stop), any later one exits at once.

    A second handler can run nested inside the first, between its bytecodes and before it sets ``stop``; ``next``
    on the counter is one C call, so exactly one handler sees 0.
    """

    def __init__(self, stop: threading.Event, exit_now=os._exit) -> None:
        self._stop = stop
        self._seen = itertools.count()
        self._exit_now = exit_now

    def __call__(self, signum: int, _frame=None) -> None:
        name = signal.Signals(signum).name
        if next(self._seen) > 0 or self._stop.is_set():
            log.error("second signal (%s), exiting without a clean stop", name)
            self._exit_now(128 + signum)  # the shell's convention for a death by that signal
            return
        log.info("%s: stopping cleanly (a second signal exits at once)", name)
        self._stop.set()


class Daemon:
    def __init__(self, config: DaemonConfig, record_path: Path | None = None, viewer_url: str | None = None) -> None:
        self.config = config
        self.robot_name = config.robot.name
        self.mode = make_mode(config)
        self.events = self.mode.events
        self.bus = Bus(config.zenoh, self.robot_name)
        if record_path is None and config.recording.enabled:
            record_path = default_recording_path(config.recording.directory, self.robot_name)
        self.recorder = None
        if record_path is not None or viewer_url:
            self.recorder = Recorder(config.recording, record_path, viewer_url, self.mode.blueprint(),
                                     self.mode.log_static)
        self._stop = threading.Event()
        self._failed = threading.Event()
        self._threads: list[threading.Thread] = []
        self.instance = f"{socket.gethostname()}-{os.getpid()}"
        self.exit_code = 0
        self.failure: str | None = None
        self._publish_failures = 0

    def start(self) -> None:
        """Open the bus, refuse to run beside another daemon of the same robot name, then start."""
        sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
        self.bus.open()
        try:
            self._refuse_duplicates()
            if self.recorder is not None:
                self.recorder.start()
                self._recorder_notices(self.recorder)
            self.mode.start()
            self.mode.declare(self.bus)
        except BaseException:
            self.bus.close()
            raise
        self.bus.hold_token("alive")
        self.bus.hold_token(f"daemon/{self.instance}")
        for name, target in (("control", self.mode.run), ("io", self._io)):
            thread = threading.Thread(target=self._supervised, args=(name, target), name=name, daemon=True)
            thread.start()
            self._threads.append(thread)
        self.events.put("info", f"daemon started: robot {self.robot_name} ({self.instance})")

    def _refuse_duplicates(self) -> None:
        timeout = self.config.zenoh.duplicate_check_s
        if timeout <= 0:
            return
        holders = self.bus.other_holders("alive", timeout) + self.bus.other_holders("daemon/*", timeout)
        if holders:
            names = sorted({h.rsplit("/", 1)[-1] for h in holders if "/daemon/" in h}) or ["(name unknown)"]
            raise DuplicateDaemon(f"robot '{self.robot_name}' is already served by daemon {', '.join(names)} "
                                  f"(keys {self.bus.prefix}/*); refusing to start a second one")

    def _supervised(self, name: str, target) -> None:
        try:
            target(self._stop)
        except Exception as error:  # noqa: BLE001 - any thread's failure must stop the arm and be seen
            self.fail(f"thread '{name}' failed: {error!r}")
        else:
            if not self._stop.is_set():
                self.fail(f"thread '{name}' ended on its own")

    def fail(self, reason: str) -> None:
        """Unrecoverable: brake the arm, report, withdraw ``alive``; ``wait`` returns and the daemon exits 1."""
        if self._failed.is_set():
            return
        self.failure = reason
        self.exit_code = 1
        fault = getattr(self.mode, "fault", None)
        if fault is not None:
            fault(reason)
        self.events.put("error", f"daemon failed, exiting: {reason}")
        try:
            self.bus.withdraw_token("alive")
            self.bus.withdraw_token(f"daemon/{self.instance}")
        except Exception as error:  # noqa: BLE001 - the session may be what failed
            log.error("could not withdraw alive: %s", error)
        self._failed.set()

    def stop(self) -> None:
        if self._stop.is_set():
            return
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=self.config.control.thread_stop_timeout_s)
        self.mode.stop()
        self.events.put("status", "daemon stopped", status="stopped")
        try:
            self._publish_and_record()
        except Exception as error:  # noqa: BLE001 - what failed before may fail again: still close cleanly
            log.error("last publish failed: %s", error)
        if self.recorder is not None:
            self.recorder.close()
        self.bus.close()

    def wait(self, duration: float | None = None) -> None:
        """Block until SIGINT/SIGTERM (or ``duration`` seconds); a second signal exits at once."""
        stop = threading.Event()
        on_signal = StopOnSignal(stop)
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, on_signal)
        deadline = None if duration is None else time.monotonic() + duration
        while not stop.is_set() and not self._failed.is_set():
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                break
            stop.wait(0.1 if left is None else min(0.1, left))
        if self._failed.is_set():  # let the control thread brake the arm to rest first
            give_up = time.monotonic() + self.config.control.fault_exit_after_s
            while time.monotonic() < give_up and not stop.is_set() and not getattr(self.mode, "at_rest", True):
                stop.wait(0.02)
        stop.set()

    def _io(self, stop: threading.Event) -> None:
        period = 1.0 / self.config.control.state_rate_hz
        while not stop.wait(period):
            self._publish_and_record()
            if getattr(self.mode, "faulted", False):
                reason = getattr(self.mode, "fault_reason", None) or getattr(getattr(self.mode, "loop", None),
                                                                             "fault_reason", None)
                self.fail(reason or "control fault")

    def _publish_and_record(self) -> None:
        events = self.events.drain()
        try:
            for event in events:  # first: an error event must get out even when the state cannot
                self.bus.publish("events", event.to_message())
            self.bus.publish("state", self.mode.state_message())
            self._publish_failures = 0
        except Exception as error:
            self._publish_failures += 1
            if self._publish_failures == 1:
                log.error("publish failed: %s", error)
            if self._publish_failures >= self.config.control.state_rate_hz:
                raise RuntimeError(f"publishing has failed for a second: {error!r}") from error
        if self.recorder is not None:
            try:
                self.recorder.at(max(self.mode.sim_time, self.recorder.time))
                for event in events:
                    self.recorder.event(event)
                self.mode.record(self.recorder)
                self._recorder_notices(self.recorder)
            except Exception as error:  # noqa: BLE001 - recording is not worth the arm: control goes on
                self._stop_recording(f"recording failed: {error!r}")

    def _recorder_notices(self, recorder: Recorder) -> None:
        """Retention deletions and the free-space check, reported as events."""
        for notice in recorder.take_notices():
            self.events.put("recording", notice)
        problem = recorder.disk_problem()
        if problem is not None:
            self._stop_recording(problem)

    def _stop_recording(self, reason: str) -> None:
        recorder, self.recorder = self.recorder, None
        self.events.put("error", f"{reason}; recording stopped, control goes on")
        try:
            # Called only while recording; a None would fail into the except below like any close failure.
            recorder.close()  # type: ignore[union-attr]
        except Exception as error:  # noqa: BLE001 - closing a broken sink may fail too
            log.error("closing the recording failed: %s", error)


def run_daemon(config: DaemonConfig, record_path: Path | None, viewer_url: str | None,
               duration: float | None = None) -> int:
    daemon = Daemon(config, record_path, viewer_url)
    try:
        daemon.start()
    except DuplicateDaemon as error:
        log.error("%s", error)
        daemon.mode.stop()
        return 1
    where = ", ".join(config.zenoh.listen) or "default endpoints"
    print(f"npst daemon: robot '{daemon.robot_name}' ready on {where}; keys {daemon.bus.prefix}/*", flush=True)
    if daemon.recorder is not None and daemon.recorder.path is not None:
        log.info("recording to %s", daemon.recorder.path)
    try:
        daemon.wait(duration)
    finally:
        daemon.stop()
        print(f"npst daemon: stopped after {daemon.mode.summary()}", flush=True)
    if daemon.failure is not None:
        log.error("%s", daemon.failure)
    return daemon.exit_code
